#pragma once
// Scenario configuration: network, demand, ego, timing, seed and references to the
// sensor and grid settings. Parsed from YAML by io/scenario_yaml.cpp (schema in
// docs/SCENARIOS.md); a user's .sumocfg becomes a ScenarioConfig with `sumocfg` set.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace ogm::core {

/// Where the road network comes from.
enum class NetworkKind {
  kGrid,    ///< netgenerate --grid
  kSpider,  ///< netgenerate --spider
  kRandom,  ///< netgenerate --rand
  kPlain,   ///< netconvert on plain XML (.nod.xml + .edg.xml [+ .con.xml])
  kFile,    ///< a ready .net.xml
};

struct NetworkConfig {
  NetworkKind kind = NetworkKind::kGrid;
  std::filesystem::path file;         ///< kFile: the .net.xml (absolute after loading)
  std::filesystem::path nodes;        ///< kPlain: .nod.xml
  std::filesystem::path edges;        ///< kPlain: .edg.xml
  std::filesystem::path connections;  ///< kPlain: optional .con.xml

  // netgenerate (kGrid, kSpider, kRandom)
  int grid_x = 3;               ///< junctions in x [-]
  int grid_y = 3;               ///< junctions in y [-]
  double grid_length = 100.0;   ///< distance between junctions [m]
  double attach_length = 0.0;   ///< streets attached at the border [m] (0 = none)
  int spider_arms = 6;          ///< axes [-]
  int spider_circles = 2;       ///< circles [-]
  double spider_radius = 80.0;  ///< distance between circles [m]
  int random_iterations = 40;   ///< random-net growth iterations [-]
  int lanes = 1;                ///< default lanes per edge [-]
  double speed = 13.89;         ///< default speed limit [m/s]
  double perturb_z = 0.0;       ///< random node elevation amplitude [m] (0 = flat)

  // netconvert/netgenerate processing (both generated and plain networks)
  bool sidewalks = true;                ///< --sidewalks.guess
  bool crossings = true;                ///< --crossings.guess
  bool bike_lanes = false;              ///< --bikelanes.guess
  bool traffic_lights = true;           ///< --tls.guess
  bool roundabouts = false;             ///< --roundabouts.guess
  std::vector<std::string> extra_args;  ///< appended verbatim to the generator's command line
};

/// What a generated flow inserts; each maps to one SUMO vehicle type (docs/SCENARIOS.md).
enum class DemandClass { kCar, kTruck, kBus, kDelivery, kMotorcycle, kBicycle, kPedestrian };

/// Random origin/destination pool of a flow.
enum class EdgePool {
  kAny,     ///< every non-internal edge that allows the class
  kFringe,  ///< edges with no predecessor (origins) / no successor (destinations)
};

/// A stream of agents with exponential inter-arrival times (a Poisson process),
/// origins and destinations drawn from the seeded RNG, routes found by SUMO's router.
struct FlowConfig {
  DemandClass cls = DemandClass::kCar;
  double rate = 300.0;  ///< mean insertions [1/h]
  EdgePool origins = EdgePool::kAny;
  EdgePool destinations = EdgePool::kAny;
  std::vector<std::string> from;  ///< explicit origin edges (override `origins`)
  std::vector<std::string> to;    ///< explicit destination edges (override `destinations`)
  double begin = 0.0;             ///< first insertion, relative to the scenario begin [s]
  double end = -1.0;              ///< last insertion, relative to begin [s] (<0: whole run)
};

struct DemandConfig {
  std::vector<FlowConfig> flows;
  std::vector<std::filesystem::path> route_files;       ///< .rou.xml, passed to SUMO as is
  std::vector<std::filesystem::path> additional_files;  ///< .add.xml / .poly.xml
};

enum class EgoMode {
  kAuto,   ///< a passenger car that stays for the requested frames
  kId,     ///< an existing vehicle by SUMO id
  kRoute,  ///< a vehicle "ego" inserted by the harness on `route`
};

struct EgoConfig {
  EgoMode mode = EgoMode::kAuto;
  std::string id;                       ///< kId
  std::vector<std::string> route;       ///< kRoute: edges (two disconnected edges are routed)
  DemandClass cls = DemandClass::kCar;  ///< kRoute: vehicle type of the ego
  double depart = -1.0;                 ///< kRoute: insertion time relative to begin [s] (<0: warm-up end)
};

struct ScenarioConfig {
  std::string name;  ///< file stem unless given
  std::string description;
  std::filesystem::path source;   ///< the scenario file or .sumocfg it came from
  std::filesystem::path sumocfg;  ///< set for a user's SUMO scenario (network/demand unused)

  NetworkConfig network;
  DemandConfig demand;
  EgoConfig ego;

  std::uint64_t seed = 1;       ///< demand RNG and SUMO's --seed
  double begin = 0.0;           ///< simulation begin [s] (sumocfg: the file's own)
  double warmup = 60.0;         ///< simulated before recording starts [s]
  double duration = 20.0;       ///< recorded time [s] (frames = duration / step_length)
  double step_length = 0.1;     ///< always 0.1 s (10 Hz); not configurable
  double max_ego_wait = 120.0;  ///< longest wait for the ego to appear after warm-up [s]

  std::string sensor = "waymo-top";    ///< sensor preset name or YAML file (absolute after loading)
  std::string grid = "default";        ///< grid preset name or YAML file (absolute after loading)
  std::vector<std::string> sumo_args;  ///< extra SUMO options, appended verbatim

  /// Frames recorded for `duration` at 10 Hz.
  int frames() const { return static_cast<int>(duration / step_length + 0.5); }
};

}  // namespace ogm::core
