#include <gtest/gtest.h>

#include "sim/rng.hpp"

using ogm::sim::Rng;

TEST(Rng, SameSeedSameSequenceDifferentSeedDifferent) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    differs = differs || x != c.uniform();
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, FirstValuesAreFixedByTheStandard) {
  // std::mt19937_64's 10000th output for the default seed is fixed by the C++ standard;
  // our mapping of the first output of seed 1 is pinned so demand stays the same everywhere.
  std::mt19937_64 e;
  e.discard(9999);
  EXPECT_EQ(e(), 9981545732273789042ULL);
  Rng r(1);
  EXPECT_DOUBLE_EQ(r.uniform(), static_cast<double>(std::mt19937_64(1)() >> 11) * 0x1.0p-53);
}

TEST(Rng, RangesAndMeans) {
  Rng r(7);
  double sum_u = 0, sum_e = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum_u += u;
    const double e = r.exponential(4.0);
    ASSERT_GE(e, 0.0);
    sum_e += e;
    const auto k = r.index(7);
    ASSERT_LT(k, 7u);
  }
  EXPECT_NEAR(sum_u / n, 0.5, 0.005);
  EXPECT_NEAR(sum_e / n, 0.25, 0.005);
}

TEST(Rng, DerivedStreamsDiffer) {
  EXPECT_NE(Rng::derive(1, 0), Rng::derive(1, 1));
  EXPECT_NE(Rng::derive(1, 0), Rng::derive(2, 0));
  EXPECT_EQ(Rng::derive(5, 3), Rng::derive(5, 3));
}
