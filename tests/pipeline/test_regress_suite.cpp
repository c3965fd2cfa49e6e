// Suite files (io/suite_yaml): schema, strict keys, per-case errors, faults, env expansion.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <set>

#include "core/error.hpp"
#include "io/suite_yaml.hpp"
#include "pipeline/regress.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {
fs::path writeSuite(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(OGM_BINARY_DIR) / "test_regress_suite";
  fs::create_directories(dir);
  const fs::path f = dir / name;
  std::ofstream(f) << text;
  return f;
}
const std::string kScenario = std::string(OGM_SOURCE_DIR) + "/scenarios/intersection.yaml";
}  // namespace

TEST(RegressSuite, ParsesCasesChecksAndDefaults) {
  const auto f = writeSuite("ok.yaml", R"(name: s
models:
  m: ${OGM_TEST_UNSET_VAR:-models}/x.h5
defaults: {frames: 40, sequences: 2, model: m}
cases:
  - name: a
    scenario: )" + kScenario + R"(
    seed: 9
    faults: [grid_mirrored, mount_height=0.25]
    checks:
      - {type: metric, metric: mse, max_ratio: 0.8}
      - {type: object_persistence, class: car, horizon: 1.0, min: 0.3}
      - {type: cells, class: road, min: 0.1, max: 0.5}
      - {type: cells, class: certain, min: 0.2, name: fused}
      - {type: ground_removal, quantity: recall, min: 0.9}
      - {type: determinism}
)");
  const auto s = io::loadSuite(f);
  ASSERT_EQ(s.cases.size(), 1u);
  const auto& c = s.cases[0];
  EXPECT_TRUE(c.error.empty()) << c.error;
  EXPECT_EQ(c.frames, 40);
  EXPECT_EQ(c.sequences, 2);
  EXPECT_EQ(*c.seed, 9u);
  EXPECT_EQ(c.model, "m");
  EXPECT_EQ(s.models.at("m"), (f.parent_path() / "models/x.h5").lexically_normal());
  ASSERT_EQ(c.faults.size(), 2u);
  EXPECT_EQ(c.faults[1].name, "mount_height");
  EXPECT_DOUBLE_EQ(c.faults[1].value, 0.25);
  ASSERT_EQ(c.checks.size(), 6u);
  EXPECT_EQ(c.checks[0].name, "metric.mse");
  EXPECT_DOUBLE_EQ(*c.checks[0].max_ratio, 0.8);
  EXPECT_EQ(c.checks[1].name, "persistence.car.1.0s");
  EXPECT_EQ(c.checks[3].name, "fused");
  EXPECT_EQ(c.checks[4].quantity, "recall");
}

TEST(RegressSuite, MalformedCaseFailsAloneWithFileLineAndKey) {
  const auto f = writeSuite("bad.yaml", "cases:\n  - name: good\n    scenario: " + kScenario +
                                            "\n    checks: [{type: determinism}]\n"
                                            "  - name: bad\n    scenario: " +
                                            kScenario +
                                            "\n    checks:\n      - {type: cells, class: road, min: abc}\n"
                                            "  - name: unknown_key\n    scenario: " +
                                            kScenario + "\n    chekcs: []\n");
  const auto s = io::loadSuite(f);
  ASSERT_EQ(s.cases.size(), 3u);
  EXPECT_TRUE(s.cases[0].error.empty());
  EXPECT_NE(s.cases[1].error.find("bad.yaml:8"), std::string::npos) << s.cases[1].error;
  EXPECT_NE(s.cases[1].error.find("'min'"), std::string::npos) << s.cases[1].error;
  EXPECT_NE(s.cases[2].error.find("unknown key 'chekcs'"), std::string::npos) << s.cases[2].error;
  const auto problems = pipeline::validateSuite(s);
  EXPECT_EQ(problems.size(), 2u);
}

TEST(RegressSuite, RejectsBadBoundsAndPredictorChecksWithoutModel) {
  auto one = [](const std::string& check, const std::string& extra = "") {
    const auto f = writeSuite("one.yaml", "cases:\n  - name: c\n    scenario: " + kScenario + "\n" + extra +
                                              "    checks:\n      - " + check + "\n");
    return io::loadSuite(f).cases.at(0).error;
  };
  EXPECT_NE(one("{type: cells, class: road}").find("needs a bound"), std::string::npos);
  EXPECT_NE(one("{type: cells, class: road, min: 2, max: 1}").find("min"), std::string::npos);
  EXPECT_NE(one("{type: cells, class: roads, min: 0}").find("unknown SMGM class or eOGM state 'roads'"),
            std::string::npos);
  // Ratios compare with persistence, which only predictor checks have.
  EXPECT_NE(one("{type: cells, class: road, max_ratio: 2}").find("unknown key 'max_ratio'"), std::string::npos);
  EXPECT_NE(one("{type: metric, metric: mse, max: 1}").find("needs the case's 'model'"), std::string::npos);
  EXPECT_NE(one("{type: metric, metric: mse, max: 1}", "    model: x.h5\n    sequences: 9\n").find("need 180 frames"),
            std::string::npos);
  EXPECT_NE(one("{type: object_persistence, class: car, horizon: 0.25, min: 0}", "    model: x.h5\n    sequences: 1\n")
                .find("multiple of 0.1"),
            std::string::npos);
  EXPECT_NE(one("{type: bogus}").find("unknown check type 'bogus'"), std::string::npos);
  EXPECT_TRUE(
      one("{type: metric, metric: is, step: 15, min_ratio: 0.5}", "    model: x.h5\n    sequences: 1\n").empty());
  // ratio_to names the reference of the ratio bounds
  const std::string m = "    model: x.h5\n    sequences: 1\n";
  EXPECT_TRUE(one("{type: metric, metric: mse, max_ratio: 0.9, ratio_to: ego_motion_persistence}", m).empty());
  EXPECT_NE(one("{type: metric, metric: mse, max_ratio: 0.9, ratio_to: oracle_motion}", m).find("unknown ratio_to"),
            std::string::npos);
  EXPECT_NE(one("{type: metric, metric: mse, max: 0.9, ratio_to: constant_velocity}", m).find("without min_ratio"),
            std::string::npos);
}

TEST(RegressSuite, WholeFileErrorsThrow) {
  EXPECT_THROW(io::loadSuite(writeSuite("empty.yaml", "cases: []\n")), core::Error);
  EXPECT_THROW(io::loadSuite(writeSuite("dup.yaml",
                                        "cases:\n  - {name: a, checks: [{type: determinism}]}\n"
                                        "  - {name: a, checks: [{type: determinism}]}\n")),
               core::Error);
  EXPECT_THROW(io::loadSuite(writeSuite("top.yaml", "cases: [{name: a}]\nextra: 1\n")), core::Error);
  EXPECT_THROW(io::loadSuite("/nonexistent/suite.yaml"), core::Error);
}

TEST(RegressSuite, FaultsParseAndUnknownOnesAreNamed) {
  EXPECT_DOUBLE_EQ(io::parseFault("mount_height").value, 0.5);
  EXPECT_DOUBLE_EQ(io::parseFault("mount_height=-0.3").value, -0.3);
  EXPECT_EQ(io::faultToString(io::parseFault("mount_height=0.5")), "mount_height=0.5");
  EXPECT_THROW(io::parseFault("grid_mirrored=1"), core::Error);
  try {
    io::parseFault("cosmic_ray");
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("temporal_fusion_off"), std::string::npos);
  }
  const auto fs = pipeline::FaultSet::from({io::parseFault("temporal_fusion_off"), io::parseFault("mount_height")});
  EXPECT_TRUE(fs.temporal_fusion_off);
  EXPECT_DOUBLE_EQ(fs.mount_height_offset, 0.5);
  EXPECT_TRUE(fs.any());
  EXPECT_FALSE(pipeline::FaultSet{}.any());
}

TEST(RegressSuite, EnvExpansion) {
  ::setenv("OGM_TEST_SUITE_VAR", "/a/b", 1);
  EXPECT_EQ(io::expandEnv("${OGM_TEST_SUITE_VAR}/m.h5"), "/a/b/m.h5");
  EXPECT_EQ(io::expandEnv("${OGM_TEST_SUITE_VAR:-x}/m.h5"), "/a/b/m.h5");
  EXPECT_EQ(io::expandEnv("${OGM_TEST_SUITE_UNSET:-x}/m.h5"), "x/m.h5");
  EXPECT_THROW(io::expandEnv("${OOPS"), core::Error);
}

TEST(RegressSuite, DefaultSuiteParsesWithEightCasesCoveringEveryScenario) {
  const auto s = io::loadSuite(fs::path(OGM_SOURCE_DIR) / "scenarios/suites/default.yaml");
  EXPECT_GE(s.cases.size(), 8u);
  std::set<std::string> scenarios;
  for (const auto& c : s.cases) {
    EXPECT_TRUE(c.error.empty()) << c.name << ": " << c.error;
    if (!c.scenario.empty()) scenarios.insert(c.scenario.filename().string());
  }
  for (const auto& e : fs::directory_iterator(fs::path(OGM_SOURCE_DIR) / "scenarios"))
    if (e.path().extension() == ".yaml") {
      EXPECT_TRUE(scenarios.count(e.path().filename().string())) << e.path();
    }
}
