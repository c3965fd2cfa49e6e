#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "pipeline/scenario_run.hpp"
#include "tests/support/shell.hpp"

namespace fs = std::filesystem;
using namespace ogm;

namespace {

const fs::path kScenarios = fs::path(OGM_SOURCE_DIR) / "scenarios";

struct OutDir {
  fs::path path = fs::temp_directory_path() / ("ogm-simulate-" + std::to_string(::getpid()));
  OutDir() { fs::create_directories(path); }
  ~OutDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

using ogm_test::slurp;

/// The agent classes each bundled scenario promises (docs/SCENARIOS.md).
const std::map<std::string, std::vector<std::string>> kPromises = {
    {"arterial", {"car", "other_vehicle"}},
    {"intersection", {"car", "bicyclist", "pedestrian"}},
    {"urban_grid", {"car", "bicyclist", "pedestrian"}},
    {"roundabout", {"car", "bicyclist", "pedestrian"}},
    {"bus_truck_intersection", {"car", "other_vehicle", "pedestrian"}},
    {"highway_merge", {"car", "other_vehicle"}},
};

}  // namespace

// Each bundled scenario, 200 frames through the runner (the traffic part only, so the
// whole set stays fast): the promised classes appear, the ego stays, some cars are near it.
class BundledScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(BundledScenario, Runs200FramesWithThePromisedClasses) {
  pipeline::RunnerOptions o;
  o.frames = 200;
  pipeline::ScenarioRunner r(kScenarios / (GetParam() + ".yaml"), o);
  std::map<std::string, std::set<std::string>> seen;
  std::set<std::string> near_cars;
  double zmin = 1e9, zmax = -1e9;
  while (!r.done()) {
    const auto& ws = r.next();
    const auto& ego = ws.egoAgent();
    EXPECT_EQ(ego.id, r.egoId());
    for (const auto& a : ws.agents) {
      seen[std::string(core::agentClassName(a.cls))].insert(a.id);
      if (!a.is_ego && a.cls == core::AgentClass::kCar && std::hypot(a.x - ego.x, a.y - ego.y) < 30.0) {
        near_cars.insert(a.id);
      }
      zmin = std::min(zmin, a.z);
      zmax = std::max(zmax, a.z);
    }
  }
  EXPECT_EQ(r.frame(), 200);
  for (const auto& cls : kPromises.at(GetParam())) EXPECT_GT(seen[cls].size(), 0u) << cls;
  EXPECT_GT(near_cars.size(), 0u);
  // arterial (a crest) and urban_grid (perturbed nodes) climb and dip.
  if (GetParam() == "arterial" || GetParam() == "urban_grid") {
    EXPECT_GT(zmax - zmin, 1.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, BundledScenario,
                         ::testing::Values("arterial", "intersection", "urban_grid", "roundabout",
                                           "bus_truck_intersection", "highway_merge"));

TEST(RunSimulate, WritesTracksAndSummary) {
  OutDir d;
  pipeline::SimulateOptions o;
  o.scenario = kScenarios / "bus_truck_intersection.yaml";
  o.out = d.path / "run";
  o.frames = 60;
  const auto r = pipeline::runSimulate(o);
  EXPECT_EQ(r.frames, 60);
  ASSERT_TRUE(fs::is_regular_file(d.path / "run" / "tracks.csv"));
  const auto summary = nlohmann::json::parse(slurp(d.path / "run" / "summary.json"));
  EXPECT_EQ(summary["frames"], 60);
  EXPECT_EQ(summary["ego_id"], r.ego_id);
  EXPECT_TRUE(summary["timing_ms"].contains("sim_step"));
  EXPECT_TRUE(summary.contains("provenance"));
  EXPECT_EQ(summary["config"]["name"], "bus_truck_intersection");
  EXPECT_GT(summary["agents_per_class"]["car"].get<int>(), 0);
  EXPECT_GT(summary["agents_per_class"]["other_vehicle"].get<int>(), 0);
  EXPECT_GT(summary["agents_per_type"]["ogm_bus"].get<int>(), 0);
  EXPECT_GT(summary["agents_per_type"]["ogm_truck"].get<int>(), 0);

  std::ifstream in(d.path / "run" / "tracks.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "step,time,id,class,x,y,z,yaw,length,width,height,speed,is_ego");
  std::set<int> ego_steps;
  const std::set<std::string> classes{"car", "other_vehicle", "bicyclist", "pedestrian"};
  int last_step = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) f.push_back(field);
    ASSERT_EQ(f.size(), 13u) << line;
    EXPECT_TRUE(classes.count(f[3])) << line;
    EXPECT_GE(std::stoi(f[0]), last_step);
    last_step = std::stoi(f[0]);
    if (f[12] == "1") {
      EXPECT_TRUE(ego_steps.insert(std::stoi(f[0])).second) << line;
      EXPECT_EQ(f[2], r.ego_id);
    }
  }
  EXPECT_EQ(ego_steps.size(), 60u);
}

TEST(RunSimulate, RenderWritesOneImageSetPerFrame) {
  OutDir d;
  pipeline::SimulateOptions o;
  o.scenario = kScenarios / "intersection.yaml";
  o.out = d.path / "run";
  o.frames = 3;
  o.render = true;
  const auto r = pipeline::runSimulate(o);
  for (int i = 0; i < 3; ++i) {
    char name[32];
    for (const char* kind : {"eogm", "smgm", "scene"}) {
      std::snprintf(name, sizeof name, "%s_%06d.png", kind, i);
      EXPECT_GT(fs::file_size(d.path / "run" / "renders" / name), 1000u) << name;
    }
  }
  EXPECT_EQ(r.summary["renders"]["frames"], 3);
}

// A missing OSMesa is tested on the real binary (tests/apps/test_cmd_simulate.cpp): the
// renderer loads libOSMesa once per process, so it cannot be unloaded here.

TEST(RunSimulate, FailedRunLeavesNoOutput) {
  OutDir d;
  pipeline::SimulateOptions o;
  o.scenario = kScenarios / "intersection.yaml";
  o.out = d.path / "run";
  o.ego = "nobody";
  EXPECT_THROW(pipeline::runSimulate(o), core::Error);
  EXPECT_FALSE(fs::exists(d.path / "run"));
  for (const auto& e : fs::directory_iterator(d.path)) ADD_FAILURE() << "left behind: " << e.path();
}

TEST(TracksCsv, FixedFormat) {
  core::WorldState ws;
  ws.time = 12.3;
  core::Agent a;
  a.id = "car.0.1";
  a.x = 1.23456;
  a.y = -2.0;
  a.z = 0.5;
  a.yaw = 3.14159265;
  a.is_ego = true;
  ws.agents.push_back(a);
  EXPECT_EQ(pipeline::tracksCsvRows(ws, 4), "4,12.3,car.0.1,car,1.235,-2.000,0.500,3.14159,4.50,1.80,1.50,0.000,1\n");
}
