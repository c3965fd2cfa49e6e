#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/scenario_yaml.hpp"

namespace fs = std::filesystem;
using namespace ogm;

namespace {
struct ScenarioDir {
  fs::path path = fs::temp_directory_path() / ("ogm-scenario-yaml-" + std::to_string(::getpid()));
  ScenarioDir() {
    fs::create_directories(path / "nets");
    std::ofstream(path / "nets" / "a.nod.xml") << "<nodes/>\n";
    std::ofstream(path / "nets" / "a.edg.xml") << "<edges/>\n";
  }
  ~ScenarioDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return path / name;
  }
};

std::string errorOf(const fs::path& f) {
  try {
    io::loadScenario(f);
  } catch (const core::Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ScenarioYaml, ParsesEveryField) {
  ScenarioDir d;
  const auto f = d.write("s.yaml", R"(name: test
description: a test
seed: 9
begin: 5
warmup: 30
duration: 12.5
sensor: waymo-top
grid: default
network:
  type: plain
  nodes: nets/a.nod.xml
  edges: nets/a.edg.xml
  bike_lanes: true
  roundabouts: true
demand:
  flows:
    - {class: car, rate: 600, origins: fringe, destinations: fringe}
    - {class: pedestrian, rate: 100, from: [e1], to: [e2, e3], begin: 2, end: 40}
ego: {route: [a, b], class: truck, depart: 20}
sumo_args: [--lateral-resolution, "0.8"]
)");
  const auto c = io::loadScenario(f);
  EXPECT_EQ(c.name, "test");
  EXPECT_EQ(c.seed, 9u);
  EXPECT_DOUBLE_EQ(c.begin, 5);
  EXPECT_DOUBLE_EQ(c.warmup, 30);
  EXPECT_EQ(c.frames(), 125);
  EXPECT_EQ(c.network.kind, core::NetworkKind::kPlain);
  EXPECT_EQ(c.network.nodes, fs::absolute(d.path / "nets" / "a.nod.xml").lexically_normal());
  EXPECT_TRUE(c.network.bike_lanes);
  EXPECT_TRUE(c.network.roundabouts);
  ASSERT_EQ(c.demand.flows.size(), 2u);
  EXPECT_EQ(c.demand.flows[0].origins, core::EdgePool::kFringe);
  EXPECT_EQ(c.demand.flows[1].cls, core::DemandClass::kPedestrian);
  EXPECT_EQ(c.demand.flows[1].to, (std::vector<std::string>{"e2", "e3"}));
  EXPECT_DOUBLE_EQ(c.demand.flows[1].end, 40);
  EXPECT_EQ(c.ego.mode, core::EgoMode::kRoute);
  EXPECT_EQ(c.ego.cls, core::DemandClass::kTruck);
  EXPECT_EQ(c.sumo_args.size(), 2u);
  const auto j = io::scenarioToJson(c);
  EXPECT_EQ(j["network"]["type"], "plain");
  EXPECT_EQ(j["demand"]["flows"][1]["class"], "pedestrian");
  EXPECT_EQ(j["ego"]["route"][1], "b");
}

TEST(ScenarioYaml, UnknownKeyNamesKeyFileAndLine) {
  ScenarioDir d;
  const auto f = d.write("k.yaml", "name: x\nnetwork:\n  type: grid\n  lanez: 2\ndemand:\n  flows: [{class: car}]\n");
  const std::string m = errorOf(f);
  EXPECT_NE(m.find("lanez"), std::string::npos) << m;
  EXPECT_NE(m.find("k.yaml:4"), std::string::npos) << m;
  const auto g = d.write("k2.yaml", "name: x\nspeed_up: 2\n");
  EXPECT_NE(errorOf(g).find("speed_up"), std::string::npos);
}

TEST(ScenarioYaml, BadValuesAreErrors) {
  ScenarioDir d;
  const std::string base = "network: {type: grid}\n";
  EXPECT_NE(errorOf(d.write("a.yaml", base + "demand: {flows: [{class: hovercraft}]}\n")).find("hovercraft"),
            std::string::npos);
  EXPECT_NE(errorOf(d.write("b.yaml", base + "demand: {flows: [{class: car, rate: -1}]}\n")).find("rate"),
            std::string::npos);
  EXPECT_NE(errorOf(d.write("c.yaml", "network: {type: file, file: nope.net.xml}\ndemand: {flows: [{class: car}]}\n"))
                .find("nope.net.xml"),
            std::string::npos);
  EXPECT_NE(errorOf(d.write("d.yaml", "network: {type: moon}\n")).find("moon"), std::string::npos);
  EXPECT_NE(errorOf(d.write("e.yaml", base)).find("no demand"), std::string::npos);
  EXPECT_NE(errorOf(d.write("f.yaml", base + "demand: {flows: [{class: car}]}\nego: {id: a, route: [b]}\n"))
                .find("exactly one"),
            std::string::npos);
  EXPECT_NE(errorOf(d.write("g.yaml", base + "demand: {flows: [{class: car}]}\nduration: zero\n")).find("duration"),
            std::string::npos);
  EXPECT_NE(errorOf(d.path / "missing.yaml").find("not found"), std::string::npos);
  EXPECT_NE(errorOf(d.write("h.yaml", "network: [\n")).find("h.yaml"), std::string::npos);
}

TEST(ScenarioYaml, EgoForms) {
  ScenarioDir d;
  const std::string base = "network: {type: grid}\ndemand: {flows: [{class: car}]}\n";
  EXPECT_EQ(io::loadScenario(d.write("a.yaml", base + "ego: auto\n")).ego.mode, core::EgoMode::kAuto);
  const auto c = io::loadScenario(d.write("b.yaml", base + "ego: {id: veh7}\n"));
  EXPECT_EQ(c.ego.mode, core::EgoMode::kId);
  EXPECT_EQ(c.ego.id, "veh7");
  EXPECT_EQ(io::loadScenario(d.write("c.yaml", base)).ego.mode, core::EgoMode::kAuto);
  EXPECT_NE(errorOf(d.write("d.yaml", base + "ego: sometimes\n")).find("sometimes"), std::string::npos);
}

TEST(ScenarioYaml, SumocfgScenario) {
  ScenarioDir d;
  const auto f = d.write("x.sumocfg", R"(<configuration>
  <input><net-file value="x.net.xml"/></input>
  <time><begin value="3"/><step-length value="0.5"/></time>
</configuration>
)");
  const auto c = io::loadScenario(f);
  EXPECT_EQ(c.sumocfg, fs::absolute(f).lexically_normal());
  EXPECT_EQ(c.ego.mode, core::EgoMode::kAuto);
  EXPECT_DOUBLE_EQ(c.warmup, 0.0);
  ASSERT_TRUE(io::sumocfgStepLength(f).has_value());
  EXPECT_DOUBLE_EQ(*io::sumocfgStepLength(f), 0.5);
  EXPECT_THROW(io::loadScenario(d.write("y.sumocfg", "hello\n")), core::Error);
}

TEST(ScenarioYaml, BundledScenariosParse) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(OGM_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const auto c = io::loadScenario(e.path());
    EXPECT_NO_THROW(io::checkScenarioSettings(c));
    EXPECT_EQ(c.name, e.path().stem().string());
    EXPECT_FALSE(c.description.empty());
    EXPECT_EQ(c.frames(), 200);
    ++n;
  }
  EXPECT_GE(n, 6);
}

TEST(ScenarioYaml, SettingsCheckNamesTheScenarioKeyAndTheReferencedFile) {
  ScenarioDir d;
  d.write("grid.yaml", "ground:\n  method: mrf\n");
  const std::string base = "network: {type: grid}\ndemand: {flows: [{class: car}]}\n";
  const auto errorOfSettings = [&](const std::string& extra) {
    const auto c = io::loadScenario(d.write("s.yaml", base + extra));  // parses: the files exist
    try {
      io::checkScenarioSettings(c);
    } catch (const core::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string e = errorOfSettings("grid: grid.yaml\n");
  EXPECT_NE(e.find("s.yaml: key 'grid'"), std::string::npos) << e;
  EXPECT_NE(e.find("grid.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("'mrf'"), std::string::npos) << e;
  e = errorOfSettings("sensor: no-such-lidar\n");
  EXPECT_NE(e.find("key 'sensor' = 'no-such-lidar'"), std::string::npos) << e;
  EXPECT_EQ(errorOfSettings("sensor: vlp-32c\ngrid: per-sweep\n"), "");
}
