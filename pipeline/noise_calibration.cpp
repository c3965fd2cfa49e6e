#include "pipeline/noise_calibration.hpp"

#include <cstdio>
#include <sstream>

#include "core/error.hpp"
#include "io/kitti.hpp"
#include "predictor/grid/segmentation_noise.hpp"

namespace ogm::pipeline {

nlohmann::json NoiseCalibrationResult::toJson() const {
  nlohmann::json j;
  j["achieved_miou"] = achieved_miou;
  j["clean_miou"] = clean_miou;
  j["frames"] = frames;
  j["points"] = points;
  j["strength"] = strength;
  j["flip_probability"] = noise.flip_probability;
  j["boundary_probability"] = noise.boundary_probability;
  j["boundary_radius"] = noise.boundary_radius;
  j["seed"] = noise.seed;
  j["confusion"] = noise.confusion;
  return j;
}

NoiseCalibrationResult calibrateNoise(const NoiseCalibrationOptions& o) {
  if (o.kitti_dirs.empty()) throw core::Error("calibrateNoise: no SemanticKITTI folder given");
  std::vector<core::LabeledCloud> clouds;
  NoiseCalibrationResult r;
  for (const auto& d : o.kitti_dirs) {
    const io::KittiReader reader(d);
    if (!reader.hasLabels()) throw core::Error("calibrateNoise: " + d.string() + " has no labels/ folder");
    std::size_t n = reader.size();
    if (o.frames_per_dir > 0 && o.frames_per_dir < n) n = o.frames_per_dir;
    for (std::size_t i = 0; i < n; ++i) {
      clouds.push_back(reader.read(i));
      r.points += clouds.back().size();
    }
  }
  if (clouds.empty()) throw core::Error("calibrateNoise: the SemanticKITTI folders hold no frames");
  r.frames = clouds.size();
  core::SegmentationNoiseConfig zero = o.base;  // strength 0: boundary errors only
  zero.flip_probability = 0.0;
  if (!zero.confusion.empty()) {
    for (int a = 0; a < core::kNumSmgmClasses; ++a)
      for (int b = 0; b < core::kNumSmgmClasses; ++b)
        zero.confusion[static_cast<std::size_t>(a * core::kNumSmgmClasses + b)] = a == b ? 1.0 : 0.0;
  }
  r.clean_miou = grid::segmentationMiou(clouds, zero);
  r.noise = grid::calibrateNoise(clouds, o.base, o.target_miou, &r.achieved_miou, &r.strength);
  return r;
}

std::string noiseGridYaml(const core::SegmentationNoiseConfig& n, const std::string& comment) {
  std::ostringstream s;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) s << "# " << line << "\n";
  char buf[64];
  auto num = [&buf](double v) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  s << "smgm:\n  noise:\n    enabled: " << (n.enabled ? "true" : "false") << "\n    seed: " << n.seed
    << "\n    flip_probability: " << num(n.flip_probability)
    << "\n    boundary_probability: " << num(n.boundary_probability)
    << "\n    boundary_radius: " << num(n.boundary_radius) << "\n";
  if (!n.confusion.empty()) {
    s << "    confusion:\n";
    for (int r = 0; r < core::kNumSmgmClasses; ++r) {
      s << "      - [";
      for (int c = 0; c < core::kNumSmgmClasses; ++c) {
        s << (c ? ", " : "") << num(n.confusion[static_cast<std::size_t>(r * core::kNumSmgmClasses + c)]);
      }
      s << "]\n";
    }
  }
  return s.str();
}

}  // namespace ogm::pipeline
