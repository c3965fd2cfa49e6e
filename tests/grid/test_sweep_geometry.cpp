#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/labeled_cloud.hpp"
#include "predictor/grid/sweep_geometry.hpp"

using namespace ogm;

namespace {
double referenceAzimuth(double y, double x) {
  const double a = std::atan2(y, x);
  return a < 0 ? a + 2 * M_PI : a;
}
/// Angular distance on the circle (0 and 2 pi are the same direction).
double circularError(double a, double b) {
  const double d = std::fabs(a - b);
  return std::min(d, 2 * M_PI - d);
}
std::uint32_t bits(float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}
}  // namespace

TEST(SweepGeometry, FastAzimuthStaysWithinItsStatedErrorAllAroundTheCircle) {
  double worst = 0;
  for (int i = 0; i < 36000; ++i) {  // every 0.01 deg, at three ranges
    const double t = i * (2 * M_PI / 36000);
    for (double r : {0.5, 12.0, 80.0}) {
      const auto x = static_cast<float>(r * std::cos(t)), y = static_cast<float>(r * std::sin(t));
      const float a = grid::fastAzimuth(y, x);
      ASSERT_GE(a, 0.f) << t;
      ASSERT_LT(a, grid::kTwoPi) << t;
      worst = std::max(worst, circularError(a, referenceAzimuth(y, x)));
    }
  }
  // the header's bound: 2.03e-4 rad at the diagonals, 1/20 of the default 0.25 deg ray bin
  EXPECT_LT(worst, 2.1e-4);
  EXPECT_GT(worst, 1.9e-4);  // the polynomial itself, not float rounding, sets it
  EXPECT_EQ(grid::fastAzimuth(0.f, 0.f), 0.f);
  EXPECT_EQ(grid::fastAzimuth(0.f, 1.f), 0.f);
  EXPECT_NEAR(grid::fastAzimuth(1.f, 0.f), M_PI / 2, 1e-6);
  EXPECT_NEAR(grid::fastAzimuth(0.f, -1.f), M_PI, 1e-6);
  EXPECT_NEAR(grid::fastAzimuth(-1.f, 0.f), 3 * M_PI / 2, 1e-6);
}

// compute() runs the widest SIMD clone this CPU has; it must give the bits of the scalar
// formula point by point (no fused multiply-adds, no reassociation), and skip
// non-finite points with range 0 and azimuth 0.
TEST(SweepGeometry, ComputeMatchesTheScalarFormulaBitForBitAndCountsNonFinitePoints) {
  core::LabeledCloud c;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-60.f, 60.f);
  for (int i = 0; i < 1003; ++i) {  // not a multiple of any vector width
    core::LabeledPoint p;
    p.x = u(rng);
    p.y = u(rng);
    p.z = u(rng) / 20.f;
    c.push_back(p);
  }
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  c.x[10] = nan;
  c.y[500] = inf;
  c.z[1002] = -inf;
  const float sx = 1.25f, sy = -0.5f;
  grid::SweepGeometry g;
  g.compute(c, sx, sy);
  ASSERT_EQ(g.valid.size(), c.size());
  EXPECT_EQ(g.non_finite, 3u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    SCOPED_TRACE(i);
    const bool finite = std::isfinite(c.x[i]) && std::isfinite(c.y[i]) && std::isfinite(c.z[i]);
    EXPECT_EQ(g.valid[i], finite ? 1 : 0);
    if (!finite) {
      EXPECT_EQ(g.range[i], 0.f);
      EXPECT_EQ(g.azimuth[i], 0.f);
      continue;
    }
    const float dx = c.x[i] - sx, dy = c.y[i] - sy;
    EXPECT_EQ(bits(g.range[i]), bits(std::sqrt(dx * dx + dy * dy)));
    EXPECT_EQ(bits(g.azimuth[i]), bits(grid::fastAzimuth(dy, dx)));
  }
  grid::SweepGeometry empty;
  empty.compute(core::LabeledCloud{}, 0.f, 0.f);  // an empty sweep is valid input
  EXPECT_TRUE(empty.range.empty());
  EXPECT_EQ(empty.non_finite, 0u);
}
