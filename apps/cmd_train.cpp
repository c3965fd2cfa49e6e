// `ogmsim train`: train ours | semantic | prednet | double-prong | ours-motion | prednet-motion
// (predictor/model/trainer.hpp).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "io/model_yaml.hpp"
#include "pipeline/provenance.hpp"
#include "predictor/model/trainer.hpp"

namespace ogm::app {
namespace {

struct Args {
  std::string data, model = "ours", config, out, device = "cpu", semantic, init;
  bool resume = false, exportw = false;
  int threads = 2, stop_after = -1;
};

const bool registered = registerCommand(
    {"train", "Train a predictor (ours, semantic, prednet, double-prong, ours-motion, prednet-motion) on a dataset", 50,
     [](CLI::App& sub) -> Runner {
       auto a = std::make_shared<Args>();
       sub.add_option("--data", a->data, "Dataset FILE.h5 with 'train' and 'val' splits (ogmsim generate)")->required();
       sub.add_option("--model", a->model,
                      "Model type: ours | semantic | prednet | double-prong | ours-motion | prednet-motion")
           ->capture_default_str();
       sub.add_option("--config", a->config, "Model YAML (predictor/configs/{paper,cpu,tiny}.yaml)")->required();
       sub.add_option("--out", a->out,
                      "Result checkpoint CKPT.h5 (best validation); beside it CKPT.last.h5 (resume state), "
                      "CKPT.log.json (per-epoch losses) and, for ours, CKPT.semantic.*")
           ->required();
       sub.add_flag("--resume", a->resume, "Continue from CKPT.last.h5 (bit-identical at the same --threads)");
       sub.add_option("--threads", a->threads,
                      "Torch threads, set explicitly (Torch's own default here is 1; 0 = all cores)")
           ->capture_default_str();
       sub.add_option("--device", a->device, "cpu or cuda (when the linked LibTorch has CUDA)")->capture_default_str();
       sub.add_option("--semantic", a->semantic, "ours: a trained semantic checkpoint instead of training one first");
       sub.add_option("--init", a->init,
                      "Fine-tune: start from this trained checkpoint (same model type and sizes; ours: with its "
                      "semantic module), fresh optimizer; a config with stage1 epochs 0 trains stage 2 only")
           ->check(CLI::ExistingFile);
       sub.add_flag("--export", a->exportw, "Write the result checkpoint without optimizer state (for distribution)");
       sub.add_option("--stop-after-epochs", a->stop_after,
                      "Stop after N epochs in this run (resume later with --resume); -1 = train to the end")
           ->capture_default_str();
       return [a] {
         model::TrainOptions o;
         o.data = a->data;
         o.out = a->out;
         o.type = model::modelTypeFromName(a->model);
         o.cfg = io::loadModelConfig(a->config);
         o.device = a->device;
         o.threads = a->threads;
         o.resume = a->resume;
         o.semantic_ckpt = a->semantic;
         o.init_ckpt = a->init;
         o.max_epochs = a->stop_after;
         o.provenance = pipeline::provenance();
         o.provenance["config_file"] = std::filesystem::absolute(a->config).string();
         const bool tty = ::isatty(2) && spdlog::get_level() <= spdlog::level::info;
         o.progress = [tty](const model::TrainProgress& p) {
           if (p.epoch_end) {
             if (tty) std::fprintf(stderr, "\r\033[K");
             spdlog::info("{} stage {} epoch {}/{}: train loss {:.6f}, val loss {:.6f}{}, {:.2f} seq/s", p.phase,
                          p.stage, p.epoch + 1, p.epochs, p.loss, p.val_loss, p.best ? " (best)" : "", p.seq_per_s);
           } else if (tty) {
             std::fprintf(stderr, "\r\033[K%s stage %d epoch %d/%d: %zu/%zu sequences, loss %.6f, %.2f seq/s",
                          p.phase.c_str(), p.stage, p.epoch + 1, p.epochs, p.done, p.total, p.loss, p.seq_per_s);
           }
         };
         const model::TrainResult r = model::train(o);
         if (!r.finished) {
           spdlog::info("stopped after {} epoch(s); continue with --resume", r.epochs_run);
           return 0;
         }
         if (a->exportw) {
           io::Checkpoint c = io::readCheckpoint(r.checkpoint, false);
           io::writeCheckpoint(r.checkpoint, c, false);
         }
         spdlog::info("best validation loss {:.6f}; checkpoint {}", r.best_val_loss, r.checkpoint.string());
         return 0;
       };
     }});
}  // namespace
}  // namespace ogm::app
