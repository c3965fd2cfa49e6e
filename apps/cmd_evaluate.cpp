// `ogmsim evaluate`: metrics table, per-step curves, plots and qualitative renders of
// checkpoints (--model, predicted here through predictor/model), prediction files made
// by any program (--pred) and the non-learned baselines (eval/evaluate_run.hpp).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "eval/evaluate_run.hpp"
#include "io/atomic.hpp"
#include "io/checkpoint.hpp"
#include "pipeline/provenance.hpp"
#include "predictor/model/model.hpp"
#include "predictor/model/predict_run.hpp"

namespace ogm::app {
namespace {

struct Args {
  std::string data, out, split = "test", baselines = "persistence,constant_velocity", device = "cpu",
                         semantic_inputs = "model";
  std::vector<std::string> models, preds;
  std::vector<std::size_t> qualitative_samples;
  std::size_t max_samples = 0;
  int threads = 2, qualitative = 3;
  float persistence_threshold = 0.65f;
};

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  if (s == "none" || s.empty()) return out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

void progress(const char* what, std::size_t done, std::size_t total) {
  if (!::isatty(2) || spdlog::get_level() > spdlog::level::info) return;
  std::fprintf(stderr, "\r%s %zu/%zu", what, done, total);
  if (done == total) std::fprintf(stderr, "\n");
}

const bool registered = registerCommand(
    {"evaluate", "Score models, prediction files and baselines on a dataset split; write a report folder", 60,
     [](CLI::App& sub) -> Runner {
       auto a = std::make_shared<Args>();
       sub.add_option("--data", a->data, "Dataset FILE.h5 (ogmsim generate)")->required();
       sub.add_option("--model", a->models, "Checkpoint to predict with and score (repeatable)");
       sub.add_option("--pred", a->preds,
                      "Prediction FILE.h5 in the `predict` layout (pred_eogm [N,15,2,H,W]) made by any program "
                      "(repeatable)");
       sub.add_option("--baselines", a->baselines,
                      "Comma-separated non-learned baselines (persistence, constant_velocity) or 'none'")
           ->capture_default_str();
       sub.add_option("--out", a->out, "Report folder DIR (replaced as a whole when complete)")->required();
       sub.add_option("--split", a->split, "Split to evaluate: train, val or test")->capture_default_str();
       sub.add_option("--max-samples", a->max_samples, "Score only the first N samples (0 = all)")
           ->capture_default_str();
       sub.add_option("--threads", a->threads, "Threads for metrics (and model inference)")->capture_default_str();
       sub.add_option("--qualitative", a->qualitative, "Qualitative cases (figures + animations)")
           ->capture_default_str();
       sub.add_option("--qualitative-samples", a->qualitative_samples,
                      "Sample indices of the split shown as qualitative cases as well (comma-separated)")
           ->delimiter(',');
       sub.add_option("--persistence-threshold", a->persistence_threshold,
                      "p(O) above which a predicted cell keeps an object (must exceed 0.5)")
           ->capture_default_str();
       sub.add_option("--device", a->device, "Device for --model inference: cpu or cuda")->capture_default_str();
       sub.add_option("--semantic-inputs", a->semantic_inputs,
                      "Comma-separated semantic inputs each 'ours' --model is scored with (a row each, named "
                      "MODEL-INPUT-semantics but for 'model'): model, persistence (latest observed class), oracle "
                      "(true future SMGM)")
           ->capture_default_str();
       return [a] {
         eval::EvaluateOptions o;
         o.data = a->data;
         o.out = a->out;
         o.split = a->split;
         o.baselines = splitList(a->baselines);
         o.max_samples = a->max_samples;
         o.threads = a->threads;
         o.config.report.qualitative_cases = a->qualitative;
         o.config.report.qualitative_samples = a->qualitative_samples;
         o.config.metrics.persistence_threshold = a->persistence_threshold;
         o.provenance = pipeline::provenance();
         o.progress = [](std::size_t d, std::size_t t) { progress("evaluate: samples", d, t); };
         // Fail on the output folder before any inference.
         {
           std::filesystem::path parent = std::filesystem::path(a->out).parent_path();
           io::ensureWritableDir(parent.empty() ? "." : parent);
         }
         // --model: predict the split into temporary prediction files, removed afterwards.
         std::unique_ptr<io::AtomicPath> tmp;
         if (!a->models.empty()) {
           std::filesystem::path parent = std::filesystem::path(a->out).parent_path();
           tmp = std::make_unique<io::AtomicPath>((parent.empty() ? std::filesystem::path(".") : parent) /
                                                  (std::filesystem::path(a->out).filename().string() + ".predictions"));
           std::filesystem::create_directories(tmp->tmp());
         }
         // --semantic-inputs: every input but 'model' applies to ours checkpoints only
         const auto inputs = splitList(a->semantic_inputs);
         if (inputs.empty()) throw core::Error("--semantic-inputs: empty list");
         for (const auto& s : inputs) model::semanticInputFromName(s);     // refuse unknown names first
         std::vector<std::pair<std::filesystem::path, std::string>> runs;  // checkpoint, semantic input
         for (const auto& ckpt : a->models) {
           const bool ours = io::readCheckpointHeader(ckpt).value("model_type", "") == "ours";
           for (const auto& s : inputs)
             if (s == "model" || ours) runs.emplace_back(ckpt, s);
         }
         for (const auto& s : inputs)
           if (s != "model" && std::none_of(runs.begin(), runs.end(), [&](const auto& r) { return r.second == s; }))
             throw core::Error("--semantic-inputs " + s + ": no --model is an 'ours' checkpoint");
         for (std::size_t i = 0; i < runs.size(); ++i) {
           const std::filesystem::path ckpt = runs[i].first;
           const std::string& sem_in = runs[i].second;
           const std::string name = ckpt.stem().string() + (sem_in == "model" ? "" : "-" + sem_in + "-semantics");
           model::PredictOptions po;
           po.model = ckpt;
           po.data = a->data;
           po.split = a->split;
           po.max_samples = a->max_samples;  // only what is scored
           po.device = a->device;
           po.threads = a->threads;
           po.semantic_input = sem_in;
           po.provenance = pipeline::provenance();
           po.out = tmp->tmp() / (std::to_string(i) + "_" + name + ".h5");
           po.progress = [&](std::size_t d, std::size_t t) {
             progress(("evaluate: predicting " + ckpt.filename().string()).c_str(), d, t);
           };
           spdlog::debug("predicting {} with {}", a->data, ckpt.string());
           const auto r = model::predictSplit(po);
           o.predictions.push_back({po.out, name, "model",
                                    ckpt.string() + (sem_in == "model" ? "" : " (semantic input: " + sem_in + ")"),
                                    r.mean_latency_ms});
         }
         for (const auto& p : a->preds) o.predictions.push_back({p, "", "pred", p, -1});
         const auto r = eval::evaluateRun(o);
         for (const auto& w : r.report.warnings) spdlog::warn("{}", w);
         std::printf("%s: %zu samples, %zu models\n", a->out.c_str(), r.samples, r.models.size());
         for (const auto& m : r.models)
           std::printf("  %-20s MSE %.4f  IS %.3f  dynamic MSE %.5f\n", m.name.c_str(), m.metrics.mse.overall.mean,
                       m.metrics.is.overall.mean, m.metrics.dynamic_mse.overall.mean);
         return 0;
       };
     }});

}  // namespace
}  // namespace ogm::app
