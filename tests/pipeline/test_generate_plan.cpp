// The run plan: a pure function of the arguments.
#include <gtest/gtest.h>

#include <set>

#include "core/error.hpp"
#include "pipeline/generate.hpp"

using namespace ogm;

namespace {
pipeline::PlanInput input(int sequences, int n_scenarios = 2, int max_frames = 200, int stride = 10) {
  pipeline::PlanInput in;
  for (int i = 0; i < n_scenarios; ++i) in.scenarios.push_back({"s" + std::to_string(i), max_frames, false});
  in.sequences = sequences;
  in.stride = stride;
  in.seed = 42;
  return in;
}
}  // namespace

TEST(GeneratePlan, EverySplitNonEmptyFromThreeSequences) {
  for (int n = 3; n <= 300; ++n) {
    for (int sc : {1, 3}) {
      const auto plan = pipeline::makePlan(input(n, sc));
      const auto w = plan.windowsPerSplit();
      ASSERT_EQ(w[0] + w[1] + w[2], static_cast<std::size_t>(n)) << n;
      EXPECT_GE(w[0], 1u) << n;
      EXPECT_GE(w[1], 1u) << n;
      EXPECT_GE(w[2], 1u) << n;
    }
  }
  const auto w = pipeline::makePlan(input(1000)).windowsPerSplit();
  EXPECT_EQ(w[0], 700u);
  EXPECT_EQ(w[1], 150u);
  EXPECT_EQ(w[2], 150u);
}

TEST(GeneratePlan, RunsFitTheScenarioAndWindowsTileThem) {
  const auto plan = pipeline::makePlan(input(100, 2, 100, 7));
  for (const auto& r : plan.runs) {
    EXPECT_LE(r.frames, 100);
    ASSERT_FALSE(r.window_starts.empty());
    EXPECT_EQ(r.window_starts.front(), 0);
    for (std::size_t k = 1; k < r.window_starts.size(); ++k) EXPECT_EQ(r.window_starts[k] - r.window_starts[k - 1], 7);
    EXPECT_EQ(r.window_starts.back() + 20, r.frames);
  }
  // Runs of one split differ by at most one window; both scenarios are used in each split.
  for (io::Split s : io::kAllSplits) {
    std::size_t lo = 1000, hi = 0;
    std::set<int> scen;
    for (const auto& r : plan.runs) {
      if (r.split != s) continue;
      lo = std::min(lo, r.window_starts.size());
      hi = std::max(hi, r.window_starts.size());
      scen.insert(r.scenario);
    }
    EXPECT_LE(hi - lo, 1u);
    EXPECT_EQ(scen.size(), 2u);
  }
}

TEST(GeneratePlan, SmallRequestsUseMoreShorterRuns) {
  const auto plan = pipeline::makePlan(input(3, 1));
  ASSERT_EQ(plan.runs.size(), 3u);
  for (const auto& r : plan.runs) EXPECT_EQ(r.frames, 20);
}

TEST(GeneratePlan, PureAndSeedSequencesFixed) {
  const auto a = pipeline::makePlan(input(50)), b = pipeline::makePlan(input(50));
  EXPECT_EQ(a.toJson(), b.toJson());
  std::set<std::uint64_t> seeds;
  for (const auto& r : a.runs) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a.runSeed(r.slot, k), b.runSeed(r.slot, k));
      EXPECT_GE(a.runSeed(r.slot, k), 1u);
      EXPECT_LT(a.runSeed(r.slot, k), 2147483648ULL);
      seeds.insert(a.runSeed(r.slot, k));
    }
  }
  EXPECT_EQ(seeds.size(), a.runs.size() * 3);  // distinct
  auto in = input(50);
  in.seed = 43;
  EXPECT_NE(pipeline::makePlan(in).runSeed(0, 0), a.runSeed(0, 0));
  // JSON round trip recomputes the same plan.
  const auto c = pipeline::RunPlan::fromJson(a.toJson());
  EXPECT_EQ(c.toJson(), a.toJson());
}

TEST(GeneratePlan, TestScenariosOnlyInTest) {
  auto in = input(60, 3);
  in.scenarios[2].test_only = true;
  const auto plan = pipeline::makePlan(in);
  for (const auto& r : plan.runs) {
    EXPECT_EQ(r.scenario == 2, r.split == io::Split::kTest) << r.slot;
  }
  in.scenarios[0].test_only = in.scenarios[1].test_only = true;
  EXPECT_THROW(pipeline::makePlan(in), core::Error);
}

TEST(GeneratePlan, ShardsPartitionThePlan) {
  const auto plan = pipeline::makePlan(input(77));
  std::set<int> all;
  for (int i = 0; i < 4; ++i) {
    for (int s : plan.shardSlots(i, 4)) EXPECT_TRUE(all.insert(s).second);
  }
  EXPECT_EQ(all.size(), plan.runs.size());
}

TEST(GeneratePlan, BadInputsAreErrors) {
  EXPECT_THROW(pipeline::makePlan(input(0)), core::Error);
  EXPECT_THROW(pipeline::makePlan(input(10, 1, 19)), core::Error);  // runs shorter than a sequence
  EXPECT_THROW(pipeline::makePlan(input(10, 1, 200, 0)), core::Error);
  auto in = input(10, 2);
  in.scenarios[1].name = "s0";
  EXPECT_THROW(pipeline::makePlan(in), core::Error);
}
