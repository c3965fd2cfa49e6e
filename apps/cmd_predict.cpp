// `ogmsim predict`: 15 predicted frames from 5 for every sample of one split
// (predictor/model/predict_run.hpp; file layout in io/predictions.hpp).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>

#include "apps/command.hpp"
#include "pipeline/provenance.hpp"
#include "predictor/model/predict_run.hpp"

namespace ogm::app {
namespace {

struct Args {
  std::string model, data, split = "test", out, device = "cpu", semantic_input = "model";
  int threads = 2;
};

const bool registered = registerCommand(
    {"predict", "Predict 15 frames from 5 for every sample of one split with a checkpoint", 55,
     [](CLI::App& sub) -> Runner {
       auto a = std::make_shared<Args>();
       sub.add_option("--model", a->model, "Checkpoint CKPT.h5 (ogmsim train)")->required();
       sub.add_option("--data", a->data, "Dataset FILE.h5")->required();
       sub.add_option("--split", a->split, "train, val or test")->capture_default_str();
       sub.add_option("--out", a->out,
                      "Prediction FILE.h5: pred_eogm [N,15,2,H,W], pred_smgm (ours), latency_ms [N], hashes")
           ->required();
       sub.add_option("--threads", a->threads, "Torch threads (0 = all cores)")->capture_default_str();
       sub.add_option("--device", a->device, "cpu or cuda")->capture_default_str();
       sub.add_option("--semantic-input", a->semantic_input,
                      "ours only, an analysis of the semantic pathway: what enters R_0 instead of the semantic "
                      "module's forecast: model, persistence (latest observed class) or oracle (true future SMGM)")
           ->capture_default_str();
       return [a] {
         model::PredictOptions o;
         o.model = a->model;
         o.data = a->data;
         o.split = a->split;
         o.out = a->out;
         o.device = a->device;
         o.threads = a->threads;
         o.semantic_input = a->semantic_input;
         o.provenance = pipeline::provenance();
         const bool tty = ::isatty(2) && spdlog::get_level() <= spdlog::level::info;
         o.progress = [tty](std::size_t d, std::size_t t) {
           if (!tty) return;
           std::fprintf(stderr, "\rpredict: %zu/%zu samples", d, t);
           if (d == t) std::fprintf(stderr, "\n");
         };
         const auto r = model::predictSplit(o);
         spdlog::info("{} samples, mean latency {:.1f} ms; wrote {}", r.samples, r.mean_latency_ms, a->out);
         return 0;
       };
     }});
}  // namespace
}  // namespace ogm::app
