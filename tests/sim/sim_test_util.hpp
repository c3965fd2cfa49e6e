#pragma once
// Helpers for sim tests: temporary folders and tiny plain-XML networks written by the test.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/config/scenario.hpp"

namespace ogm::simtest {

/// A fresh folder under the system temp dir, removed on destruction.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag) {
    path = std::filesystem::temp_directory_path() /
           ("ogm-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  static int& counter() {
    static int c = 0;
    return c;
  }
};

inline void writeFile(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

/// Two straight 200 m roads (one lane each way, no junction geometry at the dead ends):
/// "east"/"west" along y = 0 and "up_e" along y = 50 climbing 10 m from x = 0 to x = 200.
/// Coordinates are kept as written (no offset normalisation).
inline core::ScenarioConfig straightRoads(const std::filesystem::path& dir) {
  writeFile(dir / "s.nod.xml", R"(<nodes>
  <node id="A" x="0" y="0" type="dead_end"/>
  <node id="B" x="200" y="0" type="dead_end"/>
  <node id="C" x="0" y="50" z="0" type="dead_end"/>
  <node id="D" x="200" y="50" z="10" type="dead_end"/>
</nodes>
)");
  writeFile(dir / "s.edg.xml", R"(<edges>
  <edge id="east" from="A" to="B" numLanes="1" speed="13.89"/>
  <edge id="west" from="B" to="A" numLanes="1" speed="13.89"/>
  <edge id="up_e" from="C" to="D" numLanes="1" speed="13.89"/>
</edges>
)");
  core::ScenarioConfig cfg;
  cfg.name = "straight";
  cfg.source = dir / "straight.yaml";
  cfg.network.kind = core::NetworkKind::kPlain;
  cfg.network.nodes = dir / "s.nod.xml";
  cfg.network.edges = dir / "s.edg.xml";
  cfg.network.sidewalks = cfg.network.crossings = cfg.network.traffic_lights = false;
  cfg.network.extra_args = {"--offset.disable-normalization"};
  cfg.warmup = 0;
  return cfg;
}

/// A small generated 3 x 3 grid with sidewalks, crossings, bike lanes and signals.
inline core::ScenarioConfig smallGrid() {
  core::ScenarioConfig cfg;
  cfg.name = "grid";
  cfg.source = "grid.yaml";
  cfg.network.kind = core::NetworkKind::kGrid;
  cfg.network.grid_x = cfg.network.grid_y = 3;
  cfg.network.grid_length = 100;
  cfg.network.attach_length = 50;
  cfg.network.bike_lanes = true;
  cfg.warmup = 30;
  cfg.seed = 4;
  core::FlowConfig cars;
  cars.rate = 1500;
  cars.origins = cars.destinations = core::EdgePool::kFringe;
  core::FlowConfig peds;
  peds.cls = core::DemandClass::kPedestrian;
  peds.rate = 1000;
  core::FlowConfig bikes;
  bikes.cls = core::DemandClass::kBicycle;
  bikes.rate = 1200;
  cfg.demand.flows = {cars, peds, bikes};
  return cfg;
}

}  // namespace ogm::simtest
