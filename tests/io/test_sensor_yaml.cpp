#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "io/sensor_yaml.hpp"
#include "tests/support/shell.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {
using ogm_test::writeTmp;
std::string errorOf(const fs::path& f) {
  return ogm_test::messageOf<core::Error>([&] { io::loadSensorConfig(f); });
}
}  // namespace

TEST(SensorYaml, PresetWithOverrides) {
  const auto f = writeTmp("ogm_sensor_ok.yaml",
                          "sensor:\n  preset: vlp-32c\n  max_range_m: 100\n  mount: {z: 1.9, yaw_deg: 1.5}\n"
                          "  dropout: {enabled: true, rate: 0.1}\n  range_noise: true\n  motion_distortion: true\n");
  const auto c = io::loadSensorConfig(f);
  EXPECT_EQ(c.preset, "vlp-32c");
  EXPECT_EQ(c.elevations_deg.size(), 32u);
  EXPECT_EQ(c.columns, 1800);
  EXPECT_DOUBLE_EQ(c.max_range_m, 100.0);
  EXPECT_DOUBLE_EQ(c.mount.z, 1.9);
  EXPECT_DOUBLE_EQ(c.mount.yaw_deg, 1.5);
  EXPECT_TRUE(c.dropout);
  EXPECT_DOUBLE_EQ(c.dropout_rate, 0.1);
  EXPECT_TRUE(c.range_noise);
  EXPECT_TRUE(c.motion_distortion);
}

TEST(SensorYaml, ScalarNamesAPresetAndUniformTablesReplaceExplicitOnes) {
  const YAML::Node n = YAML::Load("hdl-64e");
  EXPECT_EQ(io::parseSensorConfig(n, "x.yaml").columns, 2083);
  const YAML::Node u = YAML::Load("{preset: vlp-32c, beams: 16, elevation_max_deg: 15, elevation_min_deg: -15}");
  const auto c = io::parseSensorConfig(u, "x.yaml");
  EXPECT_TRUE(c.elevations_deg.empty());
  EXPECT_EQ(core::raysPerSweep(c), 16 * 1800);
}

TEST(SensorYaml, RoundTripsThroughItsYamlForm) {
  core::SensorConfig c = core::sensorPreset("os1-64");
  c.grazing_dropout = true;
  c.grazing_angle_deg = 70;
  c.mount.pitch_deg = -2;
  const auto back = io::parseSensorConfig(io::sensorConfigToYaml(c), "x.yaml");
  EXPECT_EQ(core::beamElevationsDeg(back), core::beamElevationsDeg(c));
  EXPECT_EQ(back.columns, c.columns);
  EXPECT_TRUE(back.grazing_dropout);
  EXPECT_DOUBLE_EQ(back.grazing_angle_deg, 70);
  EXPECT_DOUBLE_EQ(back.mount.pitch_deg, -2);
}

TEST(SensorYaml, BadInputNamesFileLineAndKey) {
  auto f = writeTmp("ogm_sensor_bad1.yaml", "sensor:\n  beams: 0\n");
  std::string m = errorOf(f);
  EXPECT_NE(m.find("'beams'"), std::string::npos) << m;
  EXPECT_NE(m.find(f.string()), std::string::npos) << m;
  f = writeTmp("ogm_sensor_bad2.yaml", "sensor:\n  max_range_m: -3\n");
  m = errorOf(f);
  EXPECT_NE(m.find("max_range_m"), std::string::npos) << m;
  f = writeTmp("ogm_sensor_bad3.yaml", "sensor:\n  preset: hdl-128\n");
  m = errorOf(f);
  EXPECT_NE(m.find("hdl-128"), std::string::npos) << m;
  EXPECT_NE(m.find(":2"), std::string::npos) << m;
  f = writeTmp("ogm_sensor_bad4.yaml", "sensor:\n  columns: 1000\n  bogus: 1\n");
  m = errorOf(f);
  EXPECT_NE(m.find("bogus"), std::string::npos) << m;
  EXPECT_NE(m.find(":3"), std::string::npos) << m;
  f = writeTmp("ogm_sensor_bad5.yaml", "sensor:\n  rotation_hz: 20\n");
  m = errorOf(f);
  EXPECT_NE(m.find("10 Hz"), std::string::npos) << m;
  f = writeTmp("ogm_sensor_bad6.yaml", "sensor:\n  columns: many\n");
  m = errorOf(f);
  EXPECT_NE(m.find("columns"), std::string::npos) << m;
  f = writeTmp("ogm_sensor_bad7.yaml", "sensor:\n  elevations_deg: []\n");
  m = errorOf(f);
  EXPECT_NE(m.find("elevations_deg"), std::string::npos) << m;
}

TEST(SensorYaml, ResolvesPresetNamesAndFiles) {
  EXPECT_EQ(io::resolveSensorConfig("").preset, "waymo-top");
  EXPECT_EQ(io::resolveSensorConfig("os1-64").columns, 1024);
  const auto f = writeTmp("ogm_sensor_ref.yaml", "sensor: {preset: hdl-64e, columns: 1000}\n");
  EXPECT_EQ(io::resolveSensorConfig(f.string()).columns, 1000);
  EXPECT_THROW(io::resolveSensorConfig("/nonexistent/sensor.yaml"), core::Error);
  EXPECT_THROW(io::resolveSensorConfig("hdl-128"), core::Error);
}
