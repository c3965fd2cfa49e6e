#include <gtest/gtest.h>

#include "core/labeled_cloud.hpp"

using namespace ogm::core;

TEST(LabeledCloud, PushAndReadBack) {
  LabeledCloud c;
  c.push_back({1.f, 2.f, 3.f, 0.5f, 18, 7, 3, 100, 3.7f, -0.05f});
  ASSERT_EQ(c.size(), 1u);
  const auto p = c.at(0);
  EXPECT_EQ(p.label, 18);
  EXPECT_EQ(p.instance, 7u);
  EXPECT_EQ(c.fineClass(0), FineClass::kRoad);
  c.clear();
  EXPECT_TRUE(c.empty());
}
