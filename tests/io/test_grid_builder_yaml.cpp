#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/grid_builder_yaml.hpp"

using namespace ogm;

namespace {
std::filesystem::path write(const std::string& name, const std::string& text) {
  const auto d = std::filesystem::path(OGM_BINARY_DIR) / "test_tmp" / "grid_yaml";
  std::filesystem::create_directories(d);
  std::ofstream(d / name) << text;
  return d / name;
}
std::string errorOf(const std::string& text) {
  try {
    io::loadGridBuilderConfig(write("bad.yaml", text));
  } catch (const core::Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(GridBuilderYaml, PresetsAndDefaults) {
  const auto d = io::resolveGridBuilderConfig("default");
  EXPECT_EQ(d.grid, core::GridSpec{});
  EXPECT_DOUBLE_EQ(d.mass_occupied, 0.95);
  EXPECT_DOUBLE_EQ(d.mass_ego, 1.0);
  EXPECT_DOUBLE_EQ(d.alpha, 0.9);
  EXPECT_TRUE(d.temporal_fusion);
  EXPECT_FALSE(d.noise.enabled);
  EXPECT_NEAR(d.dynamic.vehicle_speed, 5.0 / 3.6, 1e-12);
  EXPECT_FALSE(io::resolveGridBuilderConfig("per-sweep").temporal_fusion);
  EXPECT_THROW(io::resolveGridBuilderConfig("nonsense"), core::Error);
}

TEST(GridBuilderYaml, ParsesEverySection) {
  const auto c = io::loadGridBuilderConfig(write("all.yaml", R"(
grid: {extent: 33.0, resolution: 0.5}
measurement: {mass_occupied: 0.9, height_limit: 2.5, azimuth_bins: 720}
fusion: {temporal: false, alpha: 0.8, keep_conflict: true}
ground: {method: fixed_height, fixed_height_threshold: 0.3}
smgm:
  ego_footprint: false
  noise: {enabled: true, seed: 9, flip_probability: 0.1}
dynamic: {vehicle_speed_kmh: 7.2, other_speed_kmh: 3.6, length_margin: 0.2}
)"));
  EXPECT_EQ(c.grid.rows, 66);
  EXPECT_EQ(c.grid.cols, 66);
  EXPECT_DOUBLE_EQ(c.mass_occupied, 0.9);
  EXPECT_EQ(c.azimuth_bins, 720);
  EXPECT_FALSE(c.temporal_fusion);
  EXPECT_TRUE(c.keep_conflict);
  EXPECT_EQ(c.ground.method, core::GroundMethod::kFixedHeight);
  EXPECT_FALSE(c.smgm_ego_footprint);
  EXPECT_TRUE(c.noise.enabled);
  EXPECT_EQ(c.noise.seed, 9u);
  EXPECT_NEAR(c.dynamic.vehicle_speed, 2.0, 1e-12);
  const auto j = io::gridBuilderToJson(c);
  EXPECT_EQ(j["ground"]["method"], "fixed_height");
  EXPECT_EQ(j["grid"]["rows"], 66);
}

TEST(GridBuilderYaml, ErrorsNameFileLineAndKey) {
  EXPECT_NE(errorOf("fusion: {alpah: 0.9}\n").find("bad.yaml:1: unknown key 'alpah'"), std::string::npos);
  EXPECT_NE(errorOf("grid: {extent: 42.0, resolution: 0.33}\n").find("whole number"), std::string::npos);
  EXPECT_NE(errorOf("measurement:\n  mass_free: 1.5\n").find("bad.yaml:2"), std::string::npos);
  EXPECT_NE(errorOf("ground: {method: mrf}\n").find("unknown"), std::string::npos);
  EXPECT_NE(errorOf("smgm:\n  noise:\n    confusion: [[1, 0]]\n").find("12 x 12"), std::string::npos);
  EXPECT_NE(errorOf("grid: {rows: 0}\n").find("positive"), std::string::npos);
}
