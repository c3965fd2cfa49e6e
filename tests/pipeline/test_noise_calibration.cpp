// pipeline/noise_calibration.hpp: calibration on SemanticKITTI-layout sweeps and the grid
// YAML it writes (read back by the grid-builder parser that scenarios use).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/config/sensor.hpp"
#include "core/error.hpp"
#include "io/grid_builder_yaml.hpp"
#include "io/kitti.hpp"
#include "pipeline/noise_calibration.hpp"
#include "predictor/grid/synthetic_sweep.hpp"

namespace fs = std::filesystem;
using namespace ogm;

namespace {
fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ogm_noisecal_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path writeSweeps(const fs::path& dir, int frames) {
  grid::SyntheticScene sc = grid::syntheticStreet();
  sc.columns = 360;
  const core::SensorConfig sensor = core::sensorPreset("waymo-top");
  io::KittiWriter w(dir / "seq", sensor);
  for (int i = 0; i < frames; ++i) w.write(grid::syntheticSweep(sc), core::Pose2{}, 0.0, 0.1 * i);
  w.finish();
  return dir / "seq";
}
}  // namespace

TEST(NoiseCalibration, ReachesTheTargetMiouAndWritesAParsableGridYaml) {
  const fs::path d = tempDir("target");
  pipeline::NoiseCalibrationOptions o;
  o.kitti_dirs = {writeSweeps(d, 2)};
  o.target_miou = 0.595;
  o.base.boundary_probability = 0.3;
  const pipeline::NoiseCalibrationResult r = pipeline::calibrateNoise(o);
  EXPECT_EQ(r.frames, 2u);
  EXPECT_GT(r.points, 0u);
  EXPECT_NEAR(r.achieved_miou, 0.595, 0.01);
  EXPECT_GT(r.clean_miou, r.achieved_miou);  // boundary errors alone leave more to flip
  EXPECT_TRUE(r.noise.enabled);
  EXPECT_GT(r.noise.flip_probability, 0.0);
  EXPECT_LT(r.noise.flip_probability, 1.0);
  EXPECT_DOUBLE_EQ(r.noise.boundary_probability, 0.3);

  const fs::path yaml = d / "noise.yaml";
  std::ofstream(yaml) << pipeline::noiseGridYaml(r.noise, "calibrated\nfor a test");
  const core::GridBuilderConfig g = io::loadGridBuilderConfig(yaml);
  EXPECT_TRUE(g.noise.enabled);
  EXPECT_DOUBLE_EQ(g.noise.flip_probability, r.noise.flip_probability);  // %.17g round-trips
  EXPECT_DOUBLE_EQ(g.noise.boundary_probability, 0.3);
  EXPECT_EQ(g.noise.seed, r.noise.seed);
  EXPECT_EQ(g.grid.rows, core::GridBuilderConfig{}.grid.rows);  // everything else default
  fs::remove_all(d);
}

TEST(NoiseCalibration, ConfusionMatrixRoundTrips) {
  core::SegmentationNoiseConfig n;
  n.enabled = true;
  n.confusion.assign(144, 0.0);
  for (int i = 0; i < 12; ++i) n.confusion[static_cast<std::size_t>(i * 12 + i)] = 1.0;
  n.confusion[1 * 12 + 1] = 0.75;
  n.confusion[1 * 12 + 2] = 0.25;
  const fs::path d = tempDir("confusion");
  std::ofstream(d / "n.yaml") << pipeline::noiseGridYaml(n, "");
  const core::GridBuilderConfig g = io::loadGridBuilderConfig(d / "n.yaml");
  EXPECT_EQ(g.noise.confusion, n.confusion);
  fs::remove_all(d);
}

// The segmenter-like error structure the experiment uses (assets/noise): calibration
// scales its off-diagonal part, reports the strength, and never produces ego or "no point".
TEST(NoiseCalibration, ScalesTheShippedSegmenterConfusion) {
  const core::GridBuilderConfig asset =
      io::loadGridBuilderConfig(fs::path(OGM_SOURCE_DIR) / "assets/noise/segmenter-confusion.yaml");
  ASSERT_EQ(asset.noise.confusion.size(), 144u);
  const fs::path d = tempDir("structured");
  pipeline::NoiseCalibrationOptions o;
  o.kitti_dirs = {writeSweeps(d, 2)};
  o.target_miou = 0.7;
  o.base = asset.noise;
  const pipeline::NoiseCalibrationResult r = pipeline::calibrateNoise(o);
  EXPECT_NEAR(r.achieved_miou, 0.7, 0.01);
  EXPECT_GT(r.strength, 0.0);
  EXPECT_LT(r.strength, 1.0);
  const auto& c = r.noise.confusion;
  constexpr int kEgo = 10;
  for (int t = 0; t < 12; ++t) {
    EXPECT_EQ(c[static_cast<std::size_t>(t * 12)], t == 0 ? 1.0 : 0.0) << t;            // never "no point"
    EXPECT_EQ(c[static_cast<std::size_t>(t * 12 + kEgo)], t == kEgo ? 1.0 : 0.0) << t;  // never ego
  }
  // a car point stays a car with 1 - s, and is otherwise reported as the asset's car row says
  EXPECT_NEAR(c[1 * 12 + 1], 1.0 - r.strength, 1e-12);
  EXPECT_NEAR(c[1 * 12 + 2], r.strength * asset.noise.confusion[1 * 12 + 2], 1e-12);
  EXPECT_EQ(r.toJson()["strength"], r.strength);
  fs::remove_all(d);
}

TEST(NoiseCalibration, RefusesFoldersWithoutLabelsAndNoInput) {
  pipeline::NoiseCalibrationOptions o;
  EXPECT_THROW(pipeline::calibrateNoise(o), core::Error);
  const fs::path d = tempDir("nolabels");
  const fs::path seq = writeSweeps(d, 1);
  fs::remove_all(seq / "labels");
  o.kitti_dirs = {seq};
  try {
    pipeline::calibrateNoise(o);
    FAIL() << "no labels accepted";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("labels"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}
