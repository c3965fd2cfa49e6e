#include <gtest/gtest.h>

#include "core/error.hpp"
#include "predictor/grid/dempster.hpp"

using ogm::grid::age;
using ogm::grid::combine;
using ogm::grid::Mass;

TEST(Dempster, VacuousMassIsTheIdentity) {
  for (Mass m : {Mass{0.3f, 0.5f}, Mass{0.95f, 0.f}, Mass{0.f, 0.95f}, Mass{0.f, 0.f}, Mass{1.f, 0.f}}) {
    float k = -1;
    const Mass a = combine(m, Mass{}, &k), b = combine(Mass{}, m);
    EXPECT_FLOAT_EQ(a.occ, m.occ);
    EXPECT_FLOAT_EQ(a.free, m.free);
    EXPECT_FLOAT_EQ(b.occ, m.occ);
    EXPECT_FLOAT_EQ(b.free, m.free);
    EXPECT_FLOAT_EQ(k, 0.f);
  }
}

TEST(Dempster, Commutative) {
  const Mass ms[] = {{0.3f, 0.5f}, {0.95f, 0.f}, {0.f, 0.95f}, {0.2f, 0.1f}, {0.6f, 0.3f}};
  for (Mass a : ms)
    for (Mass b : ms) {
      float k1 = 0, k2 = 0;
      const Mass x = combine(a, b, &k1), y = combine(b, a, &k2);
      EXPECT_NEAR(x.occ, y.occ, 1e-6f);
      EXPECT_NEAR(x.free, y.free, 1e-6f);
      EXPECT_NEAR(k1, k2, 1e-6f);
    }
}

TEST(Dempster, HandComputedCase) {
  // Prior m_O = 0.6, m_E = 0.2 aged with alpha = 0.9: m_O- = min(0.54, 0.8) = 0.54,
  // m_E- = min(0.18, 0.4) = 0.18, m_U- = 0.28. Measurement z_E = 0.95 (z_U = 0.05).
  const Mass prior = age({0.6f, 0.2f}, 0.9f);
  EXPECT_FLOAT_EQ(prior.occ, 0.54f);
  EXPECT_FLOAT_EQ(prior.free, 0.18f);
  float k = 0;
  const Mass post = combine(prior, {0.f, 0.95f}, &k);
  // K = m_E- z_O + m_O- z_E = 0 + 0.54 * 0.95 = 0.513
  EXPECT_NEAR(k, 0.513f, 1e-6f);
  // m_O = (0.54 * 0.05 + 0.28 * 0 + 0) / 0.487 = 0.027 / 0.487
  EXPECT_NEAR(post.occ, 0.027f / 0.487f, 1e-6f);
  // m_E = (0.18 * 0.05 + 0.28 * 0.95 + 0.18 * 0.95) / 0.487 = (0.009 + 0.266 + 0.171) / 0.487
  EXPECT_NEAR(post.free, 0.446f / 0.487f, 1e-6f);
}

TEST(Dempster, AgeingCapsByTheOtherMass) {
  const Mass m = age({0.95f, 0.f}, 0.9f);
  EXPECT_FLOAT_EQ(m.occ, 0.855f);
  EXPECT_FLOAT_EQ(m.free, 0.f);
  // alpha = 1 keeps the masses.
  const Mass k = age({0.4f, 0.6f}, 1.f);
  EXPECT_FLOAT_EQ(k.occ, 0.4f);
  EXPECT_FLOAT_EQ(k.free, 0.6f);
}

TEST(Dempster, EgoMassOneStaysOccupiedWhateverThePrior) {
  const Mass post = combine(age({0.f, 0.95f}, 0.9f), {1.f, 0.f});
  EXPECT_FLOAT_EQ(post.occ, 1.f);
  EXPECT_FLOAT_EQ(post.free, 0.f);
}

TEST(Dempster, TotalConflictTakesTheMeasurement) {
  float k = 0;
  const Mass post = combine({1.f, 0.f}, {0.f, 1.f}, &k);
  EXPECT_FLOAT_EQ(k, 1.f);
  EXPECT_FLOAT_EQ(post.occ, 0.f);
  EXPECT_FLOAT_EQ(post.free, 1.f);
}

TEST(Dempster, RepeatedMeasurementsConverge) {
  Mass m{};
  for (int i = 0; i < 20; ++i) m = combine(age(m, 0.9f), {0.95f, 0.f});
  EXPECT_GT(m.occ, 0.99f);
  EXPECT_NEAR(ogm::grid::pignistic(m), 0.5f * (1 - m.free) + 0.5f * m.occ, 1e-7f);
  EXPECT_FLOAT_EQ(ogm::grid::pignistic(Mass{}), 0.5f);
}

TEST(Dempster, FuseGridChecksSpecsAndFillsConflict) {
  ogm::core::GridSpec s{2, 2, 1.0};
  ogm::core::EvidentialGrid prior(s), meas(s), post;
  prior.occ = {0.9f, 0.f, 0.f, 0.5f};
  meas.free = {0.95f, 0.95f, 0.f, 0.f};
  std::vector<float> k;
  ogm::grid::fuseGrid(prior, meas, 0.9f, post, &k);
  ASSERT_EQ(k.size(), 4u);
  EXPECT_NEAR(k[0], 0.81f * 0.95f, 1e-6f);
  EXPECT_FLOAT_EQ(k[1], 0.f);
  EXPECT_NEAR(post.occ[3], 0.45f, 1e-6f);  // vacuous measurement: aged prior
  ogm::core::EvidentialGrid other(ogm::core::GridSpec{3, 2, 1.0});
  EXPECT_THROW(ogm::grid::fuseGrid(prior, other, 0.9f, post), ogm::core::Error);
}
