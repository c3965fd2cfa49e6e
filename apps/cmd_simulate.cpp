// `ogmsim simulate SCENARIO --out DIR [--frames N] [--ego ID|auto] [--seed S] [--export-kitti] [--render]`
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/command.hpp"
#include "pipeline/scenario_run.hpp"

namespace ogm::app {
namespace {

struct SimulateArgs {
  std::string scenario;
  std::string out;
  int frames = -1;
  std::string ego;
  std::uint64_t seed = 0;
  bool export_kitti = false;
  bool render = false;
};

const bool registered = registerCommand(
    {"simulate", "Run one scenario (YAML or .sumocfg); write tracks, a summary and later stages' outputs to DIR", 10,
     [](CLI::App& sub) -> Runner {
       auto a = std::make_shared<SimulateArgs>();
       sub.add_option("scenario", a->scenario, "Scenario YAML (scenarios/*.yaml) or a SUMO .sumocfg")->required();
       sub.add_option("--out", a->out, "Output folder DIR (written atomically, replaced if it exists)")->required();
       sub.add_option("--frames", a->frames, "Frames to record at 10 Hz (default: the scenario's duration)")
           ->check(CLI::PositiveNumber);
       sub.add_option("--ego", a->ego, "Ego vehicle: a SUMO vehicle id, or 'auto' (default: the scenario's choice)");
       auto* seed = sub.add_option("--seed", a->seed, "Seed for demand and SUMO (default: the scenario's)");
       sub.add_flag("--export-kitti", a->export_kitti, "Also write SemanticKITTI sweeps to DIR/kitti/sequences/00");
       sub.add_flag("--render", a->render,
                    "Also write DIR/renders/{eogm,smgm,scene}_NNNNNN.png per frame (OSMesa, headless)");
       return [a, seed] {
         pipeline::SimulateOptions o;
         o.scenario = a->scenario;
         o.out = a->out;
         o.frames = a->frames;
         o.ego = a->ego;
         if (seed->count() > 0) o.seed = a->seed;
         o.export_kitti = a->export_kitti;
         o.render = a->render;
         const bool tty = ::isatty(2) && spdlog::get_level() <= spdlog::level::info;
         if (tty) {
           o.progress = [](int frame, int frames) {
             if ((frame + 1) % 10 == 0 || frame + 1 == frames) {
               std::fprintf(stderr, "\rsimulate: frame %d/%d", frame + 1, frames);
               if (frame + 1 == frames) std::fprintf(stderr, "\n");
             }
           };
         }
         const auto r = pipeline::runSimulate(o);
         spdlog::info("simulate: {} frames, ego '{}', sim_step median {:.3f} ms; wrote {}", r.frames, r.ego_id,
                      r.summary["timing_ms"].value("sim_step", 0.0), r.out.string());
         return 0;
       };
     }});

}  // namespace
}  // namespace ogm::app
