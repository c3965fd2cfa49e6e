#include <gtest/gtest.h>

#include <cmath>

#include "core/pose.hpp"
#include "predictor/grid/synthetic_sweep.hpp"

using namespace ogm;

TEST(SyntheticSweep, FlatGroundRangeMatchesBeamElevation) {
  grid::SyntheticScene sc;
  sc.road_half_width = 0;
  sc.columns = 8;
  const core::LabeledCloud c = grid::syntheticSweep(sc);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(c.z[i], 0.f, 1e-4f);
    const double el = (2.4 - 20.0 * c.ring[i] / 63.0) * core::kPi / 180.0;
    EXPECT_NEAR(c.range[i], 2.1 / std::sin(-el), 1e-3);
  }
  EXPECT_GT(c.size(), 8u * 40u);
}

TEST(SyntheticSweep, BoxGetsItsLabelAndInstance) {
  grid::SyntheticScene sc;
  sc.columns = 360;
  sc.boxes.push_back({10, 0, 0, 4, 2, 0, 1.5, 1, 7});
  const core::LabeledCloud c = grid::syntheticSweep(sc);
  std::size_t n = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.instance[i] != 7) continue;
    ++n;
    EXPECT_EQ(c.label[i], 1);
    if (c.z[i] < 1.49f) {
      EXPECT_NEAR(c.x[i], 8.f, 1e-3f);  // the front face (else the top)
    }
  }
  EXPECT_GT(n, 10u);
}
