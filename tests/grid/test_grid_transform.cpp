#include <gtest/gtest.h>

#include "core/error.hpp"
#include "predictor/grid/grid_transform.hpp"

using namespace ogm;

namespace {
core::EvidentialGrid withBlock(const core::GridSpec& s, double x, double y) {
  core::EvidentialGrid g(s);
  const auto c = s.cellOrThrow(x, y);
  g.occ[s.index(c.row, c.col)] = 0.95f;
  return g;
}
}  // namespace

TEST(ShiftGrid, PureTranslationShiftsByWholeCells) {
  const core::GridSpec s{128, 128, 0.33};
  const core::EvidentialGrid prev = withBlock(s, 5.1, -2.0);
  const auto pc = s.cellOrThrow(5.1, -2.0);
  for (int n : {1, 3, 10}) {
    // Ego drives n cells forward along world +x (heading east).
    const core::Pose2 p0{100.0, 50.0, 0.0}, p1{100.0 + n * s.resolution, 50.0, 0.0};
    core::EvidentialGrid out;
    grid::shiftGrid(prev, p0, p1, out);
    EXPECT_FLOAT_EQ(out.occ[s.index(pc.row, pc.col - n)], 0.95f) << n;
    double total = 0;
    for (float v : out.occ) total += v;
    EXPECT_FLOAT_EQ(static_cast<float>(total), 0.95f);
    // Cells entering at the front (the last n columns) are unknown.
    for (int r = 0; r < s.rows; ++r)
      for (int c = s.cols - n; c < s.cols; ++c) EXPECT_EQ(out.occ[s.index(r, c)], 0.f);
  }
  // Heading north and driving 2 cells north: the same 2-column shift in the ego frame.
  const core::Pose2 q0{0, 0, core::kPi / 2}, q1{0, 2 * s.resolution, core::kPi / 2};
  core::EvidentialGrid out;
  grid::shiftGrid(prev, q0, q1, out);
  EXPECT_FLOAT_EQ(out.occ[s.index(pc.row, pc.col - 2)], 0.95f);
}

TEST(ShiftGrid, NinetyDegreeTurnRotates) {
  const core::GridSpec s{64, 64, 0.5};
  // An object 6 m ahead of the ego; the ego then turns 90 deg left in place: the object is
  // now 6 m to its right (y = -6).
  const core::EvidentialGrid prev = withBlock(s, 6.25, 0.25);
  core::EvidentialGrid out;
  grid::shiftGrid(prev, {3, 4, 0.3}, {3, 4, 0.3 + core::kPi / 2}, out);
  const auto c = s.cellOrThrow(0.25, -6.25);
  EXPECT_FLOAT_EQ(out.occ[s.index(c.row, c.col)], 0.95f);
  double total = 0;
  for (float v : out.occ) total += v;
  EXPECT_FLOAT_EQ(static_cast<float>(total), 0.95f);
}

TEST(ShiftGrid, RejectsAliasing) {
  core::EvidentialGrid g(core::GridSpec{4, 4, 1.0});
  EXPECT_THROW(grid::shiftGrid(g, {}, {}, g), core::Error);
}
