#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "core/pose.hpp"
#include "fixtures.hpp"
#include "lidar/lidar.hpp"

using namespace ogm;
using core::FineClass;

namespace {

core::SensorConfig clean(core::SensorConfig c = core::sensorPreset("waymo-top")) {
  c.range_noise = c.dropout = c.grazing_dropout = c.motion_distortion = false;
  return c;
}

lidar::LidarOptions flatOptions() {
  lidar::LidarOptions o;
  o.world.terrain_drop_m = 0.0;  // the empty network's terrain lies exactly at z = 0
  o.world.procedural_buildings = o.world.procedural_props = false;
  return o;
}

template <typename T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool identical(const core::LabeledCloud& a, const core::LabeledCloud& b) {
  return sameBytes(a.x, b.x) && sameBytes(a.y, b.y) && sameBytes(a.z, b.z) && sameBytes(a.intensity, b.intensity) &&
         sameBytes(a.range, b.range) && sameBytes(a.time_offset, b.time_offset) && sameBytes(a.label, b.label) &&
         sameBytes(a.ring, b.ring) && sameBytes(a.column, b.column) && sameBytes(a.instance, b.instance);
}

}  // namespace

TEST(Lidar, WallAtAKnownDistanceReturnsThatRange) {
  core::RoadGeometry g;
  g.polygons.push_back(lidar::test::box("wall", 20, -40, 30, 40, 30));
  lidar::Lidar lidar(g, clean(), 1, flatOptions());
  const lidar::Sensor& s = lidar.sensor();
  const auto cloud = lidar.sweep(lidar::test::egoOnly());
  std::size_t n = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.fineClass(i) != FineClass::kBuilding) continue;
    const Eigen::Vector3d d = s.direction(cloud.ring[i], cloud.column[i]);
    if (d.x() < 0.8) continue;  // the front face x = 20
    const double expected = 20.0 / d.x();
    EXPECT_NEAR(cloud.range[i], expected, 2e-3 * expected) << i;
    EXPECT_NEAR(cloud.x[i], 20.0, 5e-3);
    ++n;
  }
  EXPECT_GT(n, 1000u);
}

TEST(Lidar, FlatGroundReturnsHeightOverSinElevation) {
  lidar::Lidar lidar(core::RoadGeometry{}, clean(), 1, flatOptions());
  const auto cloud = lidar.sweep(lidar::test::egoOnly());
  const double h = 2.1;
  std::size_t n = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.fineClass(i) != FineClass::kOtherGround) continue;
    const double e = lidar.sensor().elevation(cloud.ring[i]);
    ASSERT_LT(e, 0.0);
    const double expected = h / std::sin(-e);
    EXPECT_NEAR(cloud.range[i], expected, 1e-4 * expected + 1e-4) << "ring " << cloud.ring[i];
    EXPECT_NEAR(cloud.z[i], 0.0, 1e-3);
    ++n;
  }
  // Every beam that reaches the ground within 75 m does, in every column (the ego's own
  // body hides none of them from 2.1 m for this sensor).
  int reaching = 0;
  for (int r = 0; r < lidar.sensor().beams(); ++r) {
    const double e = lidar.sensor().elevation(r);
    if (e < 0 && h / std::sin(-e) < 75.0) ++reaching;
  }
  EXPECT_EQ(n, static_cast<std::size_t>(reaching) * 2650u);
  EXPECT_EQ(lidar.lastStats().rays, 169600u);
}

TEST(Lidar, CarAtAKnownPoseYieldsCarPointsWithItsInstanceInsideItsBox) {
  lidar::Lidar lidar(lidar::test::straightStreet(), clean(), 1);
  auto s = lidar::test::egoOnly();
  const core::Agent car = lidar::test::car("veh7", 7, 12, -1.6, 0.3);
  s.agents.push_back(car);
  const auto cloud = lidar.sweep(s);
  std::size_t n = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.instance[i] != 7) continue;
    EXPECT_EQ(cloud.fineClass(i), FineClass::kCar);
    // Ego frame = world frame here (ego at the origin, heading +x).
    const double dx = cloud.x[i] - car.x, dy = cloud.y[i] - car.y;
    const double lx = std::cos(car.yaw) * dx + std::sin(car.yaw) * dy;
    const double ly = -std::sin(car.yaw) * dx + std::cos(car.yaw) * dy;
    EXPECT_LE(std::abs(lx), 0.5 * car.length + 1e-3);
    EXPECT_LE(std::abs(ly), 0.5 * car.width + 1e-3);
    EXPECT_GE(cloud.z[i], -1e-3);
    EXPECT_LE(cloud.z[i], car.height + 1e-3);
    ++n;
  }
  EXPECT_GT(n, 100u);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.fineClass(i) == FineClass::kCar) {
      EXPECT_EQ(cloud.instance[i], 7u);
    }
  }
  EXPECT_EQ(lidar.instances().at(7), "veh7");
}

TEST(Lidar, EgoBodyIsLabeledEgo) {
  core::SensorConfig c = clean(core::sensorPreset("hdl-64e"));
  c.mount.z = 1.8;  // just above the roof, so the steep beams see the cabin
  lidar::Lidar lidar(lidar::test::straightStreet(), c, 1);
  const auto cloud = lidar.sweep(lidar::test::egoOnly());
  std::size_t n = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.fineClass(i) != FineClass::kEgo) continue;
    EXPECT_EQ(cloud.instance[i], 1u);
    EXPECT_LE(std::abs(cloud.x[i]), 2.25 + 1e-3);
    EXPECT_LE(cloud.z[i], 1.5 + 1e-3);
    ++n;
  }
  EXPECT_GT(n, 10u);
}

TEST(Lidar, EveryPresetCastsItsNominalRayCount) {
  // Inside a closed room every ray returns: points == rays, for every preset.
  core::RoadGeometry g;
  g.polygons.push_back(lidar::test::box("room", -30, -30, 30, 30, 12));
  for (const auto& name : core::sensorPresetNames()) {
    core::SensorConfig c = clean(core::sensorPreset(name));
    c.min_range_m = 0.01;  // the ego's own roof counts as a return too
    lidar::Lidar lidar(g, c, 1, flatOptions());
    const auto cloud = lidar.sweep(lidar::test::egoOnly());
    EXPECT_EQ(lidar.lastStats().rays, static_cast<std::size_t>(core::raysPerSweep(core::sensorPreset(name)))) << name;
    EXPECT_EQ(cloud.size(), lidar.lastStats().rays) << name;
    // Columns and rings are within range and ordered by column.
    for (std::size_t i = 1; i < cloud.size(); ++i) ASSERT_LE(cloud.column[i - 1], cloud.column[i]);
  }
}

TEST(Lidar, SameSeedSameCloudByteForByteWhateverTheThreads) {
  core::SensorConfig c = core::sensorPreset("waymo-top");
  c.range_noise = c.dropout = c.grazing_dropout = c.motion_distortion = true;
  c.dropout_rate = 0.1;
  auto prev = lidar::test::egoOnly(-1.0, 0, 0, 4, 0.4);
  auto cur = lidar::test::egoOnly(0, 0, 0, 5, 0.5);
  prev.agents.push_back(lidar::test::car("a", 3, 10, -1.6, 0.0));
  cur.agents.push_back(lidar::test::car("a", 3, 11, -1.6, 0.0));
  lidar::LidarOptions one, two;
  one.threads = 1;
  two.threads = 2;
  lidar::Lidar a(lidar::test::straightStreet(), c, 42, one), b(lidar::test::straightStreet(), c, 42, two);
  lidar::Lidar other(lidar::test::straightStreet(), c, 43, two);
  const auto ca = a.sweep(prev, cur), cb = b.sweep(prev, cur), cc = other.sweep(prev, cur);
  EXPECT_GT(ca.size(), 50000u);
  EXPECT_TRUE(identical(ca, cb));
  EXPECT_FALSE(identical(ca, cc));
  EXPECT_TRUE(identical(ca, a.sweep(prev, cur)));  // and again
}

TEST(Lidar, DropOutRateIsWithinToleranceOfItsSetting) {
  const auto base = lidar::Lidar(core::RoadGeometry{}, clean(), 1, flatOptions()).sweep(lidar::test::egoOnly());
  for (double rate : {0.05, 0.3}) {
    core::SensorConfig c = clean();
    c.dropout = true;
    c.dropout_rate = rate;
    lidar::Lidar l(core::RoadGeometry{}, c, 1, flatOptions());
    const auto cloud = l.sweep(lidar::test::egoOnly());
    const double kept = static_cast<double>(cloud.size()) / static_cast<double>(base.size());
    EXPECT_NEAR(kept, 1.0 - rate, 0.01) << rate;
  }
}

TEST(Lidar, RangeNoiseHasItsStandardDeviation) {
  core::SensorConfig c = clean();
  c.range_noise = true;
  c.range_noise_stddev_m = 0.05;
  lidar::Lidar l(core::RoadGeometry{}, c, 1, flatOptions());
  const auto cloud = l.sweep(lidar::test::egoOnly());
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double e = l.sensor().elevation(cloud.ring[i]);
    const double err = cloud.range[i] - 2.1 / std::sin(-e);
    sum += err;
    sum2 += err * err;
    ++n;
  }
  ASSERT_GT(n, 10000u);
  EXPECT_NEAR(sum / n, 0.0, 0.002);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.05, 0.002);
}

TEST(Lidar, GrazingDropOutRemovesFarGroundReturns) {
  core::SensorConfig c = clean();
  c.grazing_dropout = true;
  c.grazing_angle_deg = 85.0;
  lidar::Lidar l(core::RoadGeometry{}, c, 1, flatOptions());
  const auto cloud = l.sweep(lidar::test::egoOnly());
  // Incidence on flat ground = 90 deg - |elevation|: beams flatter than 5 deg thin out.
  const auto base = lidar::Lidar(core::RoadGeometry{}, clean(), 1, flatOptions()).sweep(lidar::test::egoOnly());
  EXPECT_LT(cloud.size(), base.size());
  // Beams steeper than 5 deg (incidence below 85 deg) are all kept.
  std::size_t steep = 0, steep_base = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    steep += l.sensor().elevation(cloud.ring[i]) < -5.0 * core::kPi / 180 ? 1 : 0;
  for (std::size_t i = 0; i < base.size(); ++i)
    steep_base += l.sensor().elevation(base.ring[i]) < -5.0 * core::kPi / 180 ? 1 : 0;
  EXPECT_EQ(steep, steep_base);
}

TEST(Lidar, IntensityFollowsReflectivityAndIncidence) {
  core::RoadGeometry g;
  g.polygons.push_back(lidar::test::box("wall", 20, -40, 30, 40, 30));
  lidar::Lidar l(g, clean(), 1, flatOptions());
  const auto cloud = l.sweep(lidar::test::egoOnly());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.fineClass(i) != FineClass::kBuilding) continue;
    const Eigen::Vector3d d = l.sensor().direction(cloud.ring[i], cloud.column[i]);
    if (d.x() < 0.8) continue;
    EXPECT_NEAR(cloud.intensity[i], lidar::reflectivity(FineClass::kBuilding) * d.x(), 1e-4);
  }
}

TEST(Lidar, MotionDistortionShiftsAFastCrossingCarByTheExpectedAmount) {
  const double v = 20.0;  // m/s, crossing from right to left 15 m ahead
  auto prev = lidar::test::egoOnly(0, 0, 0, 9, 0.9);
  auto cur = lidar::test::egoOnly(0, 0, 0, 10, 1.0);
  prev.agents.push_back(lidar::test::car("x", 9, 15, 1.0 - v * 0.1, core::kPi / 2));
  cur.agents.push_back(lidar::test::car("x", 9, 15, 1.0, core::kPi / 2));
  core::SensorConfig off = clean(), on = clean();
  on.motion_distortion = true;
  lidar::Lidar lo(core::RoadGeometry{}, off, 1, flatOptions()), ln(core::RoadGeometry{}, on, 1, flatOptions());
  const auto a = lo.sweep(prev, cur), b = ln.sweep(prev, cur);
  auto meanY = [](const core::LabeledCloud& c, double* mean_dt) {
    double y = 0, dt = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (c.instance[i] != 9) continue;
      y += c.y[i];
      dt += c.time_offset[i];
      ++n;
    }
    if (mean_dt) *mean_dt = dt / n;
    return y / n;
  };
  double dt_off = 0, dt_on = 0;
  const double y_off = meanY(a, &dt_off), y_on = meanY(b, &dt_on);
  EXPECT_EQ(dt_off, 0.0);
  EXPECT_NEAR(dt_on, -0.05, 0.01);  // seen straight ahead: mid-sweep
  EXPECT_NEAR(y_on - y_off, v * dt_on, 0.15);
  // Each point lies on the car at the time its column fired.
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (b.instance[i] != 9) continue;
    const double cy = 1.0 + v * b.time_offset[i];
    EXPECT_LE(std::abs(b.x[i] - 15.0), 0.5 * 1.9 + 1e-2);
    EXPECT_LE(std::abs(b.y[i] - cy), 0.5 * 4.5 + 1e-2);
  }
}

TEST(Lidar, MotionDistortionKeepsTheStaticWorldInPlaceWhileTheEgoMoves) {
  core::RoadGeometry g;
  g.polygons.push_back(lidar::test::box("wall", 30, -40, 40, 40, 30));
  core::SensorConfig on = clean();
  on.motion_distortion = true;
  lidar::Lidar l(g, on, 1, flatOptions());
  const auto prev = lidar::test::egoOnly(-2.0, 0, 0, 0, 0.0), cur = lidar::test::egoOnly(0, 0, 0, 1, 0.1);
  const auto cloud = l.sweep(prev, cur);
  std::size_t n = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.fineClass(i) != FineClass::kBuilding || std::abs(cloud.y[i]) > 20 || cloud.x[i] < 25) continue;
    EXPECT_NEAR(cloud.x[i], 30.0, 5e-3);  // in the ego frame at t, the wall is 30 m ahead
    // ... but the range was measured from where the sensor was when the column fired.
    const Eigen::Vector3d d = l.sensor().direction(cloud.ring[i], cloud.column[i]);
    const double ego_x = -2.0 * (-cloud.time_offset[i] / 0.1);
    EXPECT_NEAR(cloud.range[i], (30.0 - ego_x) / d.x(), 1e-2);
    ++n;
  }
  EXPECT_GT(n, 1000u);
}

TEST(Lidar, RejectsABadSensorAndAStateWithoutEgo) {
  core::SensorConfig c;
  c.rotation_hz = 20.0;
  EXPECT_THROW(lidar::Lidar(core::RoadGeometry{}, c, 1), core::Error);
  lidar::Lidar l(core::RoadGeometry{}, clean(), 1, flatOptions());
  core::WorldState empty;
  EXPECT_THROW(l.sweep(empty), core::Error);
}

TEST(Lidar, BareLoopTracesTheSameRays) {
  lidar::Lidar l(lidar::test::straightStreet(), clean(), 1);
  const auto cloud = l.sweep(lidar::test::egoOnly());
  // Every return of the sweep is a hit of the bare loop (min range and drop-out aside).
  EXPECT_GE(l.traceBare(), cloud.size());
  EXPECT_LE(l.traceBare(), cloud.size() + 100u);
}

// The AVX-512 kernels (taken where the CPU has them) and the portable path give the same
// cloud byte for byte: presets with 32 and 64 beams, a beam count that is no multiple of
// the packet height or of 16, a column count that leaves a partial last block, intensity
// and motion distortion on and off. Without AVX-512 both sides run the portable path.
TEST(Lidar, SimdKernelsGiveThePortableCloudByteForByte) {
  auto prev = lidar::test::egoOnly(-1.0, 0, 0, 4, 0.4);
  auto cur = lidar::test::egoOnly(0, 0, 0, 5, 0.5);
  for (int k = 0; k < 6; ++k) {
    prev.agents.push_back(lidar::test::car("a" + std::to_string(k), 3 + k, 8.0 + 4 * k, k % 2 ? 1.6 : -1.6, 0.0));
    cur.agents.push_back(lidar::test::car("a" + std::to_string(k), 3 + k, 9.0 + 4 * k, k % 2 ? 1.6 : -1.6, 0.0));
  }
  core::SensorConfig odd = clean();
  odd.beams = 11;
  odd.columns = 1001;
  for (const auto& base : {clean(), clean(core::sensorPreset("vlp-32c")), clean(core::sensorPreset("os1-64")), odd}) {
    for (int variant = 0; variant < 3; ++variant) {
      core::SensorConfig c = base;
      c.motion_distortion = variant == 1;
      c.intensity_model = variant != 2;
      lidar::LidarOptions simd, portable;
      simd.threads = portable.threads = 2;
      portable.simd = false;
      lidar::Lidar a(lidar::test::straightStreet(), c, 5, simd), b(lidar::test::straightStreet(), c, 5, portable);
      const auto ca = a.sweep(prev, cur), cb = b.sweep(prev, cur);
      EXPECT_GT(ca.size(), 1000u) << base.preset << " " << variant;
      EXPECT_TRUE(identical(ca, cb)) << base.preset << " beams " << c.beams << " variant " << variant;
      core::LabeledCloud reused = cb;  // a reused cloud (larger or smaller before) ends up the same
      a.sweep(cur, cur, reused);
      EXPECT_TRUE(identical(a.sweep(cur), reused)) << base.preset << " " << variant;
    }
  }
}
