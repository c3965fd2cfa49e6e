// `ogmsim evaluate`: metrics table, per-step curves, plots and qualitative renders of
// checkpoints (--model, predicted through pipeline/evaluate_models.hpp), prediction files
// made by any program (--pred) and the non-learned baselines (eval/evaluate_run.hpp).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <sstream>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "eval/evaluate_run.hpp"
#include "pipeline/evaluate_models.hpp"
#include "pipeline/provenance.hpp"

namespace ogm::app {
namespace {

struct Args {
  std::string data, out,
      split = "test", baselines = "persistence,constant_velocity,ego_motion_persistence,oracle_motion", device = "cpu",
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
                      "Comma-separated non-learned references (persistence, constant_velocity, "
                      "ego_motion_persistence, oracle_motion: an oracle, it reads the true future) or 'none'")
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
         pipeline::EvaluateModelsOptions m;
         eval::EvaluateOptions& o = m.eval;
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
         for (const auto& p : a->preds) o.predictions.push_back({p, "", "pred", p, -1});
         m.models.assign(a->models.begin(), a->models.end());
         m.semantic_inputs = splitList(a->semantic_inputs);
         m.device = a->device;
         m.predict_progress = [](const std::string& ckpt, std::size_t d, std::size_t t) {
           progress(("evaluate: predicting " + ckpt).c_str(), d, t);
         };
         const auto r = pipeline::evaluateModels(std::move(m));
         for (const auto& w : r.report.warnings) spdlog::warn("{}", w);
         std::printf("%s: %zu samples, %zu models\n", a->out.c_str(), r.samples, r.models.size());
         for (const auto& row : r.models)
           std::printf("  %-20s MSE %.4f  IS %.3f  dynamic MSE %.5f\n", row.name.c_str(), row.metrics.mse.overall.mean,
                       row.metrics.is.overall.mean, row.metrics.dynamic_mse.overall.mean);
         return 0;
       };
     }});

}  // namespace
}  // namespace ogm::app
