#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/pose.hpp"
#include "lidar/sensor.hpp"

using namespace ogm;

TEST(SensorConfig, PresetsHaveTheirNominalRayCounts) {
  EXPECT_EQ(core::raysPerSweep(core::sensorPreset("waymo-top")), 64 * 2650);
  EXPECT_EQ(core::raysPerSweep(core::sensorPreset("hdl-64e")), 64 * 2083);
  EXPECT_EQ(core::raysPerSweep(core::sensorPreset("vlp-32c")), 32 * 1800);
  EXPECT_EQ(core::raysPerSweep(core::sensorPreset("os1-64")), 64 * 1024);
  EXPECT_EQ(core::raysPerSweep(core::SensorConfig{}), 64 * 2650);  // the default is waymo-top
  for (const auto& n : core::sensorPresetNames()) EXPECT_NO_THROW(core::validateSensorConfig(core::sensorPreset(n)));
}

TEST(SensorConfig, WaymoTopIsUniformFromPlus2p4ToMinus17p6) {
  const auto e = core::beamElevationsDeg(core::sensorPreset("waymo-top"));
  ASSERT_EQ(e.size(), 64u);
  EXPECT_DOUBLE_EQ(e.front(), 2.4);
  EXPECT_DOUBLE_EQ(e.back(), -17.6);
  EXPECT_NEAR(e[1] - e[0], -20.0 / 63.0, 1e-12);
}

TEST(SensorConfig, Vlp32cUsesItsNonUniformFactoryAngles) {
  const auto e = core::beamElevationsDeg(core::sensorPreset("vlp-32c"));
  ASSERT_EQ(e.size(), 32u);
  EXPECT_DOUBLE_EQ(e.front(), 15.0);
  EXPECT_DOUBLE_EQ(e.back(), -25.0);
  EXPECT_DOUBLE_EQ(e[1], 10.333);
  // Dense around the horizon (1/3 deg), sparse at the ends (~5 deg and ~10 deg).
  EXPECT_NEAR(e[10] - e[11], 0.333, 1e-9);
  EXPECT_NEAR(e[0] - e[1], 4.667, 1e-9);
  EXPECT_NEAR(e[30] - e[31], 9.361, 1e-9);
}

TEST(SensorConfig, Hdl64eHasTwoBlocks) {
  const auto e = core::beamElevationsDeg(core::sensorPreset("hdl-64e"));
  ASSERT_EQ(e.size(), 64u);
  EXPECT_DOUBLE_EQ(e.front(), 2.0);
  EXPECT_NEAR(e.back(), -24.33, 1e-9);
  EXPECT_NEAR(e[0] - e[1], 1.0 / 3.0, 1e-9);
  EXPECT_NEAR(e[62] - e[63], 0.5, 1e-9);
}

TEST(SensorConfig, BadConfigurationsNameTheKey) {
  auto expectError = [](core::SensorConfig c, const std::string& key) {
    try {
      core::validateSensorConfig(c);
      FAIL() << "no error for " << key;
    } catch (const core::Error& e) {
      EXPECT_NE(std::string(e.what()).find("'" + key + "'"), std::string::npos) << e.what();
    }
  };
  core::SensorConfig c;
  c.beams = 0;
  expectError(c, "beams");
  c = {};
  c.min_range_m = -1;
  expectError(c, "min_range_m");
  c = {};
  c.max_range_m = -5;
  expectError(c, "max_range_m");
  c = {};
  c.rotation_hz = 20;
  expectError(c, "rotation_hz");
  c = {};
  c.columns = 0;
  expectError(c, "columns");
  c = {};
  c.dropout_rate = 1.5;
  expectError(c, "dropout_rate");
  c = {};
  c.elevations_deg = {10.0, 95.0};
  expectError(c, "elevations_deg");
  try {
    core::sensorPreset("hdl-128");
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("hdl-128"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("waymo-top"), std::string::npos);
  }
}

TEST(Sensor, RejectsRotationRatesOtherThan10Hz) {
  core::SensorConfig c;
  c.rotation_hz = 5.0;
  try {
    lidar::Sensor s(c);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("10 Hz"), std::string::npos) << e.what();
  }
}

TEST(Sensor, ColumnsCoverOneTurnAndTheLast100ms) {
  const lidar::Sensor s(core::sensorPreset("waymo-top"));
  EXPECT_EQ(s.rays(), 64 * 2650);
  EXPECT_DOUBLE_EQ(s.columnTimeOffset(0), -0.1);
  EXPECT_LT(s.columnTimeOffset(s.columns() - 1), 0.0);
  EXPECT_NEAR(s.columnTimeOffset(s.columns() - 1), -0.1 / 2650, 1e-12);
  // Column 0 looks backwards, the middle column forwards, turning clockwise.
  EXPECT_LT(s.direction(32, 0).x(), -0.9);
  EXPECT_GT(s.direction(32, s.columns() / 2).x(), 0.9);
  EXPECT_GT(s.direction(32, s.columns() / 4).y(), 0.9);  // a quarter turn later: left
  for (int r : {0, 63}) EXPECT_NEAR(s.direction(r, 17).norm(), 1.0, 1e-12);
  EXPECT_NEAR(std::asin(s.direction(0, 5).z()) * 180.0 / core::kPi, 2.4, 1e-9);
}

TEST(Sensor, MountPoseIsApplied) {
  core::SensorConfig c;
  c.mount.x = 1.0;
  c.mount.z = 1.9;
  c.mount.yaw_deg = 90.0;
  const lidar::Sensor s(c);
  const Eigen::Vector3d p = s.mount() * Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 1.0, 1e-12);
  EXPECT_NEAR(p.z(), 1.9, 1e-12);
}
