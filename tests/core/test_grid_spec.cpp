#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/grid_spec.hpp"

using namespace ogm::core;

TEST(GridSpec, PointAheadLandsRightOfCentreAndLeftLandsAbove) {
  const GridSpec g;  // 128 x 128 at 0.33 m
  const Cell ahead = g.cellOrThrow(1.0, 0.0);
  EXPECT_EQ(ahead.row, 64);
  EXPECT_GT(ahead.col, 64);
  EXPECT_EQ(ahead.col, 64 + 3);
  const Cell left = g.cellOrThrow(0.0, 1.0);
  EXPECT_LT(left.row, 64);
  EXPECT_EQ(left.row, 64 - 4);  // floor(64 - 3.03)
  EXPECT_EQ(left.col, 64);
}

TEST(GridSpec, RoundTripThroughCellCentres) {
  const GridSpec g{100, 80, 0.25};
  for (int r = 0; r < g.rows; r += 7)
    for (int c = 0; c < g.cols; c += 5) {
      const auto p = g.cellCentre(r, c);
      const auto cell = g.cell(p.x(), p.y());
      ASSERT_TRUE(cell.has_value());
      EXPECT_EQ(cell->row, r);
      EXPECT_EQ(cell->col, c);
    }
}

TEST(GridSpec, OutsideAndErrors) {
  const GridSpec g;
  EXPECT_FALSE(g.cell(30.0, 0.0).has_value());
  EXPECT_THROW(g.cellOrThrow(99.0, 0.0), Error);
  try {
    g.cellOrThrow(99.0, 0.0);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outside the grid"), std::string::npos);
  }
  EXPECT_THROW((GridSpec{0, 10, 0.3}.validate()), Error);
  EXPECT_THROW(GridSpec::fromExtent(42.0, 42.0, 0.33), Error);
  const GridSpec h = GridSpec::fromExtent(42.24, 42.24, 0.33);
  EXPECT_EQ(h.rows, 128);
  EXPECT_EQ(h.cols, 128);
}
