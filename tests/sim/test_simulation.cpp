#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/error.hpp"
#include "core/pose.hpp"
#include "sim/simulation.hpp"
#include "sim_test_util.hpp"

namespace fs = std::filesystem;
using namespace ogm;

namespace {
const core::Agent* find(const core::WorldState& ws, const std::string& id) {
  for (const auto& a : ws.agents) {
    if (a.id == id) return &a;
  }
  return nullptr;
}
}  // namespace

// libsumo reports the front bumper; the box centre lies half a length behind it, and SUMO's
// angle (clockwise from north, degrees) becomes yaw (counter-clockwise from east, radians).
TEST(Simulation, BumperToCentreAndYawOnStraightEastWestRoads) {
  simtest::TempDir dir("straight");
  sim::Simulation sim(simtest::straightRoads(dir.path));
  // Front bumpers at 100 m along each lane, standing still.
  sim.addVehicle("w", {"west"}, core::DemandClass::kCar, -1, 100.0, 0.0);
  sim.addVehicle("e", {"east"}, core::DemandClass::kCar, -1, 100.0, 0.0);
  sim.addVehicle("u", {"up_e"}, core::DemandClass::kTruck, -1, 100.0, 0.0);
  sim.step();
  const auto ws = sim.state();
  ASSERT_EQ(ws.agents.size(), 3u);
  const core::Agent* w = find(ws, "w");
  const core::Agent* e = find(ws, "e");
  const core::Agent* u = find(ws, "u");
  ASSERT_TRUE(w && e && u);

  // Westbound: lane from x = 200 to x = 0, right-hand traffic puts it north of the axis.
  EXPECT_NEAR(std::abs(w->yaw), core::kPi, 1e-6);
  EXPECT_NEAR(w->length, 5.0, 1e-9);
  EXPECT_NEAR(w->x, 200.0 - 100.0 + 2.5, 0.05);  // front at x = 100, centre 2.5 m east of it
  EXPECT_NEAR(w->y, 1.6, 0.01);
  EXPECT_NEAR(w->z, 0.0, 1e-6);
  // Eastbound: front at x = 100, centre 2.5 m west of it, south of the axis.
  EXPECT_NEAR(e->yaw, 0.0, 1e-6);
  EXPECT_NEAR(e->x, 100.0 - 2.5, 0.05);
  EXPECT_NEAR(e->y, -1.6, 0.01);
  EXPECT_EQ(e->cls, core::AgentClass::kCar);

  // Climbing road: 10 m over 200 m; the ground under the centre is below the bumper's.
  EXPECT_EQ(u->cls, core::AgentClass::kOtherVehicle);
  EXPECT_EQ(u->shape, core::FineClass::kTruck);
  const double grade = 10.0 / 200.0;
  const double half = 0.5 * u->length;
  const double cos_a = 1.0 / std::sqrt(1.0 + grade * grade);
  EXPECT_NEAR(u->yaw, 0.0, 1e-6);
  EXPECT_NEAR(u->x, 100.0 * cos_a - half, 0.1);
  EXPECT_NEAR(u->z, (100.0 * cos_a - half) * grade, 0.05);
  EXPECT_NEAR(u->height, 2.4, 1e-9);

  // A moving vehicle: the centre trails the bumper along the heading.
  sim.addVehicle("m", {"east"}, core::DemandClass::kCar, -1, 10.0, 10.0);
  for (int i = 0; i < 10; ++i) sim.step();
  const auto ws2 = sim.state();
  const core::Agent* m = find(ws2, "m");
  ASSERT_TRUE(m);
  EXPECT_GT(m->speed, 5.0);
  EXPECT_NEAR(m->yaw, 0.0, 1e-6);
  EXPECT_NEAR(m->y, -1.6, 0.01);
}

TEST(Simulation, InstancesInOrderOfAppearanceEgoIsOne) {
  simtest::TempDir dir("inst");
  sim::Simulation sim(simtest::straightRoads(dir.path));
  sim.addVehicle("b", {"east"}, core::DemandClass::kCar, -1, 50.0, 0.0);
  sim.addVehicle("a", {"west"}, core::DemandClass::kCar, -1, 50.0, 0.0);
  sim.step();
  sim.setEgo("b");
  auto ws = sim.state();
  EXPECT_EQ(ws.ego_id, "b");
  EXPECT_EQ(ws.egoAgent().instance, 1u);
  EXPECT_EQ(find(ws, "a")->instance, 2u);
  EXPECT_NEAR(ws.ego.x, ws.egoAgent().x, 1e-12);
  sim.addVehicle("c", {"west"}, core::DemandClass::kBicycle, -1, 10.0, 0.0);
  sim.step();
  ws = sim.state();
  EXPECT_EQ(find(ws, "c")->instance, 3u);
  EXPECT_EQ(find(ws, "c")->cls, core::AgentClass::kBicyclist);
  EXPECT_EQ(find(ws, "a")->instance, 2u);
  EXPECT_EQ(ws.step, 1);
  // Sorted by id.
  for (std::size_t i = 1; i < ws.agents.size(); ++i) EXPECT_LT(ws.agents[i - 1].id, ws.agents[i].id);
}

TEST(Simulation, OnePerProcess) {
  simtest::TempDir dir("one");
  sim::Simulation sim(simtest::straightRoads(dir.path));
  EXPECT_TRUE(sim::Simulation::active());
  EXPECT_THROW(sim::Simulation second(simtest::straightRoads(dir.path)), core::Error);
}

TEST(Simulation, RoadGeometryClassifiesLanesJunctionsAndAdditionalShapes) {
  simtest::TempDir dir("geom");
  auto cfg = simtest::smallGrid();
  simtest::writeFile(dir.path / "city.poly.xml", R"(<additional>
  <poly id="house" type="building" color="200,0,0" fill="1" layer="1" shape="10,10 30,10 30,30 10,30">
    <param key="height" value="12.5"/>
  </poly>
  <poi id="oak" type="tree" color="0,200,0" x="40" y="60"/>
</additional>
)");
  cfg.demand.additional_files = {dir.path / "city.poly.xml"};
  sim::Simulation sim(cfg);
  const auto& g = sim.roadGeometry();
  std::set<core::LaneKind> kinds;
  for (const auto& l : g.lanes) {
    kinds.insert(l.kind);
    EXPECT_GE(l.centre.size(), 2u) << l.id;
    EXPECT_GT(l.width, 0.0) << l.id;
    EXPECT_FALSE(l.allowed.empty()) << l.id;
    if (l.kind == core::LaneKind::kSidewalk) {
      EXPECT_EQ(l.allowed, std::vector<std::string>{"pedestrian"});
    }
    if (l.kind == core::LaneKind::kBikeLane) {
      EXPECT_EQ(l.allowed, std::vector<std::string>{"bicycle"});
    }
  }
  for (auto k : {core::LaneKind::kRoad, core::LaneKind::kBikeLane, core::LaneKind::kSidewalk, core::LaneKind::kCrossing,
                 core::LaneKind::kWalkingArea}) {
    EXPECT_TRUE(kinds.count(k)) << static_cast<int>(k);
  }
  int tls = 0;
  for (const auto& j : g.junctions) {
    EXPECT_FALSE(j.id.empty());
    EXPECT_NE(j.id.front(), ':');
    EXPECT_GE(j.polygon.size(), 3u) << j.id;
    tls += j.traffic_light;
  }
  EXPECT_GE(g.junctions.size(), 9u);
  EXPECT_GE(tls, 4);                                     // the inner junctions of a 3x3 grid are signalised
  EXPECT_LT(tls, static_cast<int>(g.junctions.size()));  // dead ends are not
  ASSERT_EQ(g.polygons.size(), 1u);
  EXPECT_EQ(g.polygons[0].type, "building");
  EXPECT_EQ(g.polygons[0].params.at("height"), "12.5");
  EXPECT_GE(g.polygons[0].shape.size(), 4u);
  ASSERT_EQ(g.pois.size(), 1u);
  EXPECT_EQ(g.pois[0].type, "tree");
  EXPECT_NEAR(g.pois[0].position.x(), 40.0, 1e-6);
  EXPECT_LT(g.min.x(), g.max.x());
  EXPECT_LT(g.min.y(), g.max.y());
}

TEST(Simulation, GeneratedDemandBringsEveryClassAndAutoEgoStays) {
  auto cfg = simtest::smallGrid();
  sim::Simulation sim(cfg);
  EXPECT_GT(sim.info().generated_vehicles, 0);
  EXPECT_GT(sim.info().generated_persons, 0);
  sim.stepUntil(cfg.begin + cfg.warmup);
  const int frames = 100;
  const std::string ego = sim.chooseEgo(cfg.ego, frames);
  EXPECT_EQ(sim.egoId(), ego);
  std::set<core::AgentClass> classes;
  for (int i = 0; i < frames; ++i) {
    sim.step();
    const auto ws = sim.state();
    EXPECT_EQ(ws.egoAgent().id, ego);
    EXPECT_EQ(ws.egoAgent().cls, core::AgentClass::kCar);
    for (const auto& a : ws.agents) classes.insert(a.cls);
  }
  EXPECT_TRUE(classes.count(core::AgentClass::kCar));
  EXPECT_TRUE(classes.count(core::AgentClass::kPedestrian));
  EXPECT_TRUE(classes.count(core::AgentClass::kBicyclist));
}

TEST(Simulation, UnknownEgoIdListsCandidates) {
  auto cfg = simtest::smallGrid();
  sim::Simulation sim(cfg);
  sim.stepUntil(cfg.warmup);
  core::EgoConfig ego;
  ego.mode = core::EgoMode::kId;
  ego.id = "no_such_car";
  try {
    sim.chooseEgo(ego, 10);
    FAIL() << "expected core::Error";
  } catch (const core::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no_such_car"), std::string::npos) << m;
    EXPECT_NE(m.find("does not exist"), std::string::npos) << m;
    EXPECT_NE(m.find("car.0."), std::string::npos) << m;  // a few candidates
  }
}

TEST(Simulation, SumoErrorsBecomeOneLineErrors) {
  simtest::TempDir dir("badnet");
  simtest::writeFile(dir.path / "bad.net.xml", "<net>\n<edge id=\"x\">\n");
  core::ScenarioConfig cfg;
  cfg.network.kind = core::NetworkKind::kFile;
  cfg.network.file = dir.path / "bad.net.xml";
  try {
    sim::Simulation sim(cfg);
    FAIL() << "expected core::Error";
  } catch (const core::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("SUMO"), std::string::npos) << m;
    EXPECT_NE(m.find("bad.net.xml"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_FALSE(sim::Simulation::active());
}

TEST(Simulation, UnknownEdgeInRouteIsAnError) {
  simtest::TempDir dir("badedge");
  sim::Simulation sim(simtest::straightRoads(dir.path));
  EXPECT_THROW(sim.addVehicle("x", {"nowhere"}, core::DemandClass::kCar), core::Error);
  EXPECT_THROW(sim.setEgo("ghost"), core::Error);
}
