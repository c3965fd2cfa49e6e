#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "core/error.hpp"
#include "pipeline/scenario_run.hpp"
#include "sim/simulation.hpp"

namespace fs = std::filesystem;
using namespace ogm;

namespace {
const fs::path kScenarios = fs::path(OGM_SOURCE_DIR) / "scenarios";
}

TEST(ScenarioRunner, FramesStepsInstancesAndEgo) {
  pipeline::RunnerOptions o;
  o.frames = 40;
  pipeline::ScenarioRunner r(kScenarios / "intersection.yaml", o);
  EXPECT_EQ(r.frames(), 40);
  EXPECT_EQ(r.egoId(), "ego");  // the scenario's route ego
  EXPECT_EQ(r.config().name, "intersection");
  EXPECT_NEAR(r.startTime(), r.config().begin + r.config().warmup, 1e-9);
  std::map<std::string, std::uint32_t> instance;
  double last_t = r.startTime();
  while (!r.done()) {
    const auto& ws = r.next();
    EXPECT_EQ(ws.step, r.frame() - 1);
    EXPECT_NEAR(ws.time - last_t, 0.1, 1e-9);
    last_t = ws.time;
    EXPECT_EQ(ws.ego_id, "ego");
    EXPECT_EQ(ws.egoAgent().instance, 1u);
    EXPECT_NEAR(ws.ego.x, ws.egoAgent().x, 1e-12);
    std::set<std::uint32_t> seen;
    for (const auto& a : ws.agents) {
      EXPECT_TRUE(seen.insert(a.instance).second) << a.id;
      auto [it, fresh] = instance.emplace(a.id, a.instance);
      EXPECT_EQ(it->second, a.instance) << a.id;
      EXPECT_GT(a.length, 0.0);
      EXPECT_TRUE(std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z));
    }
  }
  EXPECT_THROW(r.next(), core::Error);
  EXPECT_FALSE(r.roadGeometry().lanes.empty());
}

TEST(ScenarioRunner, OptionsOverrideSeedAndEgo) {
  pipeline::RunnerOptions o;
  o.frames = 5;
  o.seed = 99;
  o.ego = "auto";
  pipeline::ScenarioRunner r(kScenarios / "intersection.yaml", o);
  EXPECT_EQ(r.seed(), 99u);
  EXPECT_EQ(r.config().ego.mode, core::EgoMode::kAuto);
  EXPECT_NE(r.egoId(), "");
  EXPECT_EQ(r.next().egoAgent().cls, core::AgentClass::kCar);
  EXPECT_NEAR(r.config().duration, 0.5, 1e-12);
}

TEST(ScenarioRunner, EgoLeavingBeforeTheRequestedFramesIsAnError) {
  pipeline::RunnerOptions o;
  o.frames = 3000;  // 300 s: the route ego leaves long before
  pipeline::ScenarioRunner r(kScenarios / "intersection.yaml", o);
  try {
    while (!r.done()) r.next();
    FAIL() << "expected core::Error";
  } catch (const core::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("left the simulation"), std::string::npos) << m;
    EXPECT_NE(m.find("of 3000 frames"), std::string::npos) << m;
  }
}
