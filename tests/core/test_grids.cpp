#include <gtest/gtest.h>

#include "core/grids.hpp"

using namespace ogm::core;

TEST(EvidentialGrid, PignisticTransform) {
  EvidentialGrid g(GridSpec{2, 2, 1.0});
  g.occ = {0.f, 0.95f, 0.f, 0.3f};
  g.free = {0.f, 0.f, 0.95f, 0.5f};
  const auto p = g.pOccupied();
  EXPECT_FLOAT_EQ(p[0], 0.5f);  // unknown
  EXPECT_FLOAT_EQ(p[1], 0.975f);
  EXPECT_FLOAT_EQ(p[2], 0.025f);
  EXPECT_FLOAT_EQ(p[3], 0.5f * 0.5f + 0.15f);
}

TEST(SemanticGrid, StartsUnobserved) {
  SemanticGrid s(GridSpec{4, 3, 0.5});
  EXPECT_EQ(s.ids.size(), 12u);
  for (auto id : s.ids) EXPECT_EQ(id, 0);
}
