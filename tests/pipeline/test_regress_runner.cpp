// `ogmsim regress` end to end on a small suite: one process per case, a crash, a timeout,
// a missing scenario and a malformed bound fail only their case; golden files are
// written by --update-golden, then compared, and a changed golden fails with diff images.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/shell.hpp"

namespace fs = std::filesystem;

namespace {
using Result = ogm_test::ShellResult;
Result run(const std::string& args, const std::string& env = "") { return ogm_test::runOgmsim(args, env); }
using ogm_test::slurp;
const fs::path kDir = fs::path(OGM_BINARY_DIR) / "test_regress_runner";
const std::string kScenario = std::string(OGM_SOURCE_DIR) + "/scenarios/intersection.yaml";
const std::string kInput = std::string(OGM_SOURCE_DIR) + "/assets/golden/regression/inputs/street_eogm_last.npy";

// Each test writes its own suite file (ctest runs the tests of this file in parallel).
fs::path suite(const std::string& golden_dir, const std::string& file_name) {
  fs::create_directories(kDir);
  const fs::path f = kDir / file_name;
  std::ofstream(f) << "name: mini\ncases:\n"
                      "  - name: golden\n    checks:\n"
                      "      - {type: golden_grid, scene: street, file: "
                   << golden_dir
                   << "/street.npy}\n"
                      "      - {type: golden_render, input: "
                   << kInput << ", file: " << golden_dir
                   << "/street.png}\n"
                      "  - name: missing_scenario\n    scenario: /nonexistent/scenario.yaml\n"
                      "    checks: [{type: agent_count, class: car, min: 1}]\n"
                      "  - name: malformed\n    scenario: "
                   << kScenario
                   << "\n"
                      "    checks: [{type: cells, class: road, min: 0.5, max: 0.1}]\n"
                      "  - name: abort\n    scenario: "
                   << kScenario
                   << "\n    checks: [{type: determinism}]\n"
                      "  - name: slow\n    scenario: "
                   << kScenario
                   << "\n    frames: 200\n    timeout: 2\n"
                      "    checks: [{type: determinism}]\n";
  return f;
}
}  // namespace

TEST(RegressRunner, BadCasesFailAloneGoldenUpdateThenCompare) {
  const fs::path golden = kDir / "golden";
  fs::remove_all(golden);
  const fs::path s = suite(golden.string(), "suite-run.yaml");
  const fs::path out = kDir / "out";

  // The golden case alone with --update-golden writes its files and passes.
  auto r = run("regress " + s.string() + " --case golden --update-golden --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(golden / "street.npy"));
  EXPECT_TRUE(fs::exists(golden / "street.png"));
  EXPECT_NE(r.out.find("new"), std::string::npos) << r.out;

  // Everything: the golden case passes, the four others fail, each with its own message.
  r = run("regress " + s.string() + " --jobs 2 --out " + out.string() + " --junit " + (kDir / "j.xml").string(),
          "OGM_REGRESS_TEST_ABORT=abort");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("1/5 cases passed"), std::string::npos) << r.out;
  const std::string x = slurp(kDir / "j.xml");
  EXPECT_NE(x.find("/nonexistent/scenario.yaml"), std::string::npos) << x;
  EXPECT_NE(x.find("min 0.5"), std::string::npos) << x;
  EXPECT_NE(x.find("killed by signal 6"), std::string::npos) << x;
  EXPECT_NE(x.find("timed out"), std::string::npos) << x;
  EXPECT_NE(x.find("name=\"golden_grid.street\""), std::string::npos) << x;
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_FALSE(summary["passed"].get<bool>());
  EXPECT_TRUE(summary["cases"][0]["passed"].get<bool>());
  EXPECT_TRUE(fs::exists(out / "index.html"));

  // A golden image that no longer matches fails with actual / expected / diff images.
  { std::ofstream f(golden / "street.png", std::ios::binary | std::ios::trunc); }
  fs::copy_file(kInput, golden / "street.npy", fs::copy_options::overwrite_existing);  // wrong shape
  r = run("regress " + s.string() + " --case golden --out " + out.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("golden_grid.street"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("golden_render.street"), std::string::npos) << r.out;

  // Unknown case names are a usage error (exit 2), not a failed suite.
  r = run("regress " + s.string() + " --case nope --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("no case named 'nope'"), std::string::npos) << r.out;
}

TEST(RegressRunner, ValidateChecksSuitesWithoutRunning) {
  fs::remove_all(kDir / "no-golden-here");
  const fs::path s = suite((kDir / "no-golden-here").string(), "suite-validate.yaml");
  auto r = run("validate " + s.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("missing_scenario"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("golden file"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("malformed"), std::string::npos) << r.out;
  r = run("validate " + std::string(OGM_SOURCE_DIR) + "/scenarios/suites/default.yaml",
          "OGM_REGRESSION_MODELS=" + std::string(OGM_SOURCE_DIR) + "/nonexistent");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("checkpoint"), std::string::npos) << r.out;
}

// --sim-cache: a fault that acts after the grid builder reuses the healthy grids, with
// the same check values as a run that simulates; a fault on the clouds re-simulates.
TEST(RegressRunner, SimCacheReusesGridsWhereTheFaultAllows) {
  fs::create_directories(kDir);
  const fs::path s = kDir / "suite-cache.yaml";
  std::ofstream(s) << "name: cache\ncases:\n  - name: c\n    scenario: " << kScenario
                   << "\n    frames: 20\n    checks:\n"
                      "      - {type: cells, class: unobserved, min: 0, max: 1}\n"
                      "      - {type: agent_occupancy, class: all, min: 0}\n"
                      "      - {type: ground_removal, quantity: height, min: -1, max: 1}\n";
  const fs::path cache = kDir / "sim-cache";
  fs::remove_all(cache);
  auto result = [&](const std::string& name) {
    return nlohmann::json::parse(slurp(kDir / name / "cases" / "c" / "result.json"));
  };
  auto go = [&](const std::string& name, const std::string& extra) {
    const auto r = run("regress " + s.string() + " --out " + (kDir / name).string() + " " + extra);
    EXPECT_EQ(r.code, 0) << r.out;
    return result(name);
  };
  const auto fresh = go("cache-fresh", "--inject-fault grid_mirrored");
  const auto written = go("cache-written", "--inject-fault grid_mirrored --sim-cache " + cache.string());
  const auto hit = go("cache-hit", "--inject-fault grid_mirrored --sim-cache " + cache.string());
  const auto cloud = go("cache-cloud", "--inject-fault mount_height=0.5 --sim-cache " + cache.string());
  EXPECT_EQ(fresh["stats"]["pipeline"]["sim_cache"], "off");
  EXPECT_EQ(written["stats"]["pipeline"]["sim_cache"], "written");
  EXPECT_EQ(hit["stats"]["pipeline"]["sim_cache"], "hit");
  EXPECT_EQ(cloud["stats"]["pipeline"]["sim_cache"], "off");
  EXPECT_EQ(hit["stats"]["pipeline"]["stage_seconds"]["lidar"].get<double>(), 0.0);
  EXPECT_EQ(hit["stats"]["digest"], fresh["stats"]["digest"]);
  ASSERT_EQ(hit["checks"].size(), fresh["checks"].size());
  for (std::size_t i = 0; i < fresh["checks"].size(); ++i)
    EXPECT_EQ(hit["checks"][i]["value"], fresh["checks"][i]["value"]) << fresh["checks"][i]["name"];
  // The cloud fault moved the ground height: it did not read the healthy grids.
  EXPECT_GT(cloud["checks"][2]["value"].get<double>(), fresh["checks"][2]["value"].get<double>() + 0.3);
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(cache)) ++entries;
  EXPECT_EQ(entries, 1u);
}
