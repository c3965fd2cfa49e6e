// `ogmsim calibrate-noise`: fit the segmentation-noise model (predictor/grid) to a target
// per-point mIoU on simulated sweeps and write a grid YAML that scenarios can name as
// `grid:` (pipeline/noise_calibration.hpp, docs/RESULTS.md).
#include <cstdio>
#include <fstream>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "io/atomic.hpp"
#include "io/grid_builder_yaml.hpp"
#include "pipeline/noise_calibration.hpp"
#include "pipeline/provenance.hpp"

namespace ogm::app {
namespace {

struct Args {
  pipeline::NoiseCalibrationOptions opts;
  std::vector<std::string> dirs;
  std::string out, json, confusion;
};

const bool registered = registerCommand(
    {"calibrate-noise",
     "Calibrate the segmentation-noise model to a per-point mIoU on SemanticKITTI-layout sweeps; write a grid YAML", 45,
     [](CLI::App& sub) -> Runner {
       auto a = std::make_shared<Args>();
       auto& o = a->opts;
       sub.add_option("kitti", a->dirs,
                      "SemanticKITTI-layout folders with labels (e.g. ogmsim simulate --export-kitti)")
           ->required()
           ->check(CLI::ExistingDirectory);
       sub.add_option("--target-miou", o.target_miou, "Per-point mIoU to reach over SMGM ids 1..11 (SalsaNext: 0.595)")
           ->capture_default_str()
           ->check(CLI::Range(0.0, 1.0));
       sub.add_option("--boundary-probability", o.base.boundary_probability,
                      "Probability that a point next to a label boundary takes its neighbour's id")
           ->capture_default_str()
           ->check(CLI::Range(0.0, 1.0));
       sub.add_option("--boundary-radius", o.base.boundary_radius, "Boundary neighbours closer than this [m]")
           ->capture_default_str()
           ->check(CLI::NonNegativeNumber);
       sub.add_option("--seed", o.base.seed, "Seed of the noise model (mixed with frame and point index)")
           ->capture_default_str();
       sub.add_option("--confusion", a->confusion,
                      "Grid YAML whose smgm.noise.confusion is the error structure to scale (off-diagonal part; "
                      "default: uniform flips to the other ids)")
           ->check(CLI::ExistingFile);
       sub.add_option("--frames", o.frames_per_dir, "Use the first N frames of each folder (0 = all)")
           ->capture_default_str();
       sub.add_option("--out", a->out, "Grid YAML to write (smgm.noise calibrated, other settings default)")
           ->required();
       sub.add_option("--json", a->json, "Also write the calibration record (JSON) here");
       return [a] {
         for (const auto& d : a->dirs) a->opts.kitti_dirs.emplace_back(d);
         if (!a->confusion.empty()) {
           a->opts.base.confusion = io::loadGridBuilderConfig(a->confusion).noise.confusion;
           if (a->opts.base.confusion.empty())
             throw core::Error(a->confusion + ": --confusion names a grid YAML without smgm.noise.confusion");
         }
         const pipeline::NoiseCalibrationResult r = pipeline::calibrateNoise(a->opts);
         char comment[512];
         std::snprintf(comment, sizeof comment,
                       "Written by ogmsim calibrate-noise: target per-point mIoU %.4f, achieved %.4f on %zu sweeps "
                       "(%zu points);\nmIoU with boundary errors only %.4f. Name this file as a scenario's `grid:`.",
                       a->opts.target_miou, r.achieved_miou, r.frames, r.points, r.clean_miou);
         const auto write = [](const std::string& path, const std::string& text) { io::writeFileAtomic(path, text); };
         write(a->out, pipeline::noiseGridYaml(r.noise, comment));
         if (!a->json.empty()) {
           nlohmann::json j = r.toJson();
           j["target_miou"] = a->opts.target_miou;
           j["kitti"] = a->dirs;
           j["provenance"] = pipeline::provenance();
           write(a->json, j.dump(2) + "\n");
         }
         std::printf(
             "%s: %s %.6f, boundary_probability %.3f -> per-point mIoU %.4f (target %.4f; "
             "%zu sweeps, boundary errors alone %.4f)\n",
             a->out.c_str(), r.noise.confusion.empty() ? "flip_probability" : "confusion strength",
             r.noise.confusion.empty() ? r.noise.flip_probability : r.strength, r.noise.boundary_probability,
             r.achieved_miou, a->opts.target_miou, r.frames, r.clean_miou);
         return 0;
       };
     }});

}  // namespace
}  // namespace ogm::app
