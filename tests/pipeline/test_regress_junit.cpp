// JUnit XML of a suite run, result JSON round trips, .npy files, synthetic golden grids.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "pipeline/regress.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {
pipeline::CaseResult sampleCase() {
  pipeline::CaseResult c;
  c.name = "crossing";
  c.seed = 7;
  c.seconds = 1.5;
  pipeline::CheckResult ok;
  ok.name = "cells.road";
  ok.type = "cells";
  ok.pass = true;
  ok.value = 0.2;
  ok.bound = "min 0.1";
  ok.limit = 0.1;
  ok.reference = NAN;
  ok.message = "cells.road: value 0.2 within min 0.1";
  pipeline::CheckResult bad = ok;
  bad.name = "metric.mse";
  bad.type = "metric";
  bad.pass = false;
  bad.value = 0.05;
  bad.bound = "max_ratio 0.8 x persistence 0.04";
  bad.limit = 0.032;
  bad.reference = 0.04;
  bad.message = "metric.mse: value 0.05 above the bound max_ratio 0.8 x persistence 0.04 (limit 0.032) <&>";
  c.checks = {ok, bad};
  c.provenance = {{"ogmsim", "0.1"}, {"git", "abc"}};
  return c;
}
}  // namespace

TEST(RegressJunit, OneTestcasePerCheckWithFailureMessageAndProvenance) {
  pipeline::CaseResult crashed;
  crashed.name = "boom";
  crashed.crashed = true;
  crashed.crash_message = "case 'boom' process killed by signal 6 (Aborted)\nlog tail";
  const std::string x = pipeline::junitXml("default", {sampleCase(), crashed}, {{"ogmsim", "0.1"}});
  EXPECT_NE(x.find("<testsuites name=\"default\" tests=\"3\" failures=\"1\" errors=\"1\""), std::string::npos) << x;
  EXPECT_NE(x.find("<testcase classname=\"default.crossing\" name=\"cells.road\""), std::string::npos) << x;
  EXPECT_NE(x.find("<failure message=\"metric.mse: value 0.05 above the bound max_ratio 0.8 x persistence 0.04 "
                   "(limit 0.032) &lt;&amp;&gt;\" type=\"metric\">"),
            std::string::npos)
      << x;
  EXPECT_NE(x.find("<property name=\"limit\" value=\"0.032\"/>"), std::string::npos) << x;
  EXPECT_NE(x.find("<property name=\"provenance.git\" value=\"abc\"/>"), std::string::npos) << x;
  EXPECT_NE(x.find("<error message=\"case &apos;boom&apos; process killed by signal 6 (Aborted)\" type=\"crash\">"),
            std::string::npos)
      << x;
  // Balanced tags.
  auto count = [&](const std::string& s) {
    std::size_t n = 0;
    for (auto p = x.find(s); p != std::string::npos; p = x.find(s, p + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<testcase "), count("</testcase>"));
  EXPECT_EQ(count("<testsuite "), count("</testsuite>"));
}

TEST(RegressJunit, CaseResultJsonRoundTrip) {
  const auto c = sampleCase();
  const auto back = pipeline::CaseResult::fromJson(c.toJson());
  EXPECT_EQ(back.name, c.name);
  ASSERT_EQ(back.checks.size(), 2u);
  EXPECT_FALSE(back.passed());
  EXPECT_DOUBLE_EQ(back.checks[1].limit, 0.032);
  EXPECT_TRUE(std::isnan(back.checks[0].reference));
  EXPECT_EQ(back.checks[1].message, c.checks[1].message);
}

TEST(RegressNpy, RoundTripAndErrors) {
  const fs::path dir = fs::path(OGM_BINARY_DIR) / "test_regress_npy";
  fs::create_directories(dir);
  pipeline::NpyArray a;
  a.shape = {2, 3, 4};
  for (int i = 0; i < 24; ++i) a.data.push_back(0.25f * i - 1);
  pipeline::writeNpy(dir / "a.npy", a);
  const auto b = pipeline::readNpy(dir / "a.npy");
  EXPECT_EQ(b.shape, a.shape);
  EXPECT_EQ(b.data, a.data);
  // NumPy's header is padded to 64 bytes.
  EXPECT_EQ((fs::file_size(dir / "a.npy") - 24 * 4) % 64, 0u);
  a.shape = {5};
  EXPECT_THROW(pipeline::writeNpy(dir / "bad.npy", a), core::Error);
  EXPECT_THROW(pipeline::readNpy(dir / "missing.npy"), core::Error);
}

TEST(RegressGolden, SyntheticGridsAreDeterministicAndFaultsMoveThem) {
  const auto a = pipeline::syntheticGoldenGrids("street", {});
  const auto b = pipeline::syntheticGoldenGrids("street", {});
  ASSERT_EQ(a.shape.size(), 4u);
  EXPECT_EQ(a.shape[0], 5u);
  EXPECT_EQ(a.shape[1], 2u);
  EXPECT_EQ(a.data, b.data);
  auto diff = [&](const pipeline::NpyArray& c) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.data.size(); ++i) n += std::fabs(a.data[i] - c.data[i]) > 1e-5f;
    return static_cast<double>(n) / static_cast<double>(a.data.size());
  };
  pipeline::FaultSet mirrored;
  mirrored.grid_mirrored = true;
  EXPECT_GT(diff(pipeline::syntheticGoldenGrids("street", mirrored)), 0.01);
  pipeline::FaultSet fusion;
  fusion.temporal_fusion_off = true;
  EXPECT_GT(diff(pipeline::syntheticGoldenGrids("street", fusion)), 0.01);
  EXPECT_THROW(pipeline::syntheticGoldenGrids("moon", {}), core::Error);
}
