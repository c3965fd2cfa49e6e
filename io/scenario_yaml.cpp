#include "io/scenario_yaml.hpp"

#include <fstream>
#include <regex>
#include <sstream>
#include <system_error>

#include "core/error.hpp"
#include "io/grid_builder_yaml.hpp"
#include "io/sensor_yaml.hpp"
#include "io/yaml.hpp"

namespace ogm::io {
namespace fs = std::filesystem;
using core::Error;

namespace {

constexpr std::pair<core::DemandClass, const char*> kDemandNames[] = {
    {core::DemandClass::kCar, "car"},
    {core::DemandClass::kTruck, "truck"},
    {core::DemandClass::kBus, "bus"},
    {core::DemandClass::kDelivery, "delivery"},
    {core::DemandClass::kMotorcycle, "motorcycle"},
    {core::DemandClass::kBicycle, "bicycle"},
    {core::DemandClass::kPedestrian, "pedestrian"},
};

constexpr std::pair<core::NetworkKind, const char*> kNetworkNames[] = {
    {core::NetworkKind::kGrid, "grid"},     {core::NetworkKind::kSpider, "spider"},
    {core::NetworkKind::kRandom, "random"}, {core::NetworkKind::kPlain, "plain"},
    {core::NetworkKind::kFile, "file"},
};

/// Resolve `rel` against `base` and require that the file exists.
fs::path existingFile(const fs::path& file, const YAML::Node& node, const std::string& key, const fs::path& base) {
  const std::string value = node.as<std::string>();
  fs::path p(value);
  if (p.is_relative()) p = base / p;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    throw Error(where(file, node) + ": key '" + key + "': file '" + value + "' not found (looked for " +
                p.lexically_normal().string() + ")");
  }
  return fs::absolute(p, ec).lexically_normal();
}

std::vector<std::string> stringList(const fs::path& file, const YAML::Node& map, const char* key) {
  std::vector<std::string> out;
  const YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) return out;
  if (n.IsScalar()) return {n.Scalar()};
  if (!n.IsSequence()) throw Error(where(file, n) + ": key '" + key + "' must be a list of strings");
  for (const auto& e : n) {
    if (!e.IsScalar()) throw Error(where(file, e) + ": key '" + key + "' must be a list of strings");
    out.push_back(e.Scalar());
  }
  return out;
}

template <typename T>
void readPositive(const fs::path& file, const YAML::Node& map, const char* key, T& out, bool allow_zero = false) {
  if (!read(file, map, key, out)) return;
  if (out < 0 || (!allow_zero && out == 0)) {
    throw Error(where(file, map[key]) + ": key '" + key + "' must be " + (allow_zero ? ">= 0" : "> 0") + " (got " +
                map[key].Scalar() + ")");
  }
}

core::DemandClass demandClass(const fs::path& file, const YAML::Node& n, const char* key) {
  const auto c = demandClassFromName(n.as<std::string>());
  if (!c) {
    throw Error(where(file, n) + ": key '" + key + "' has an unknown class '" + n.Scalar() +
                "' (allowed: car, truck, bus, delivery, motorcycle, bicycle, pedestrian)");
  }
  return *c;
}

core::EdgePool edgePool(const fs::path& file, const YAML::Node& map, const char* key) {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) return core::EdgePool::kAny;
  const std::string v = n.as<std::string>();
  if (v == "any") return core::EdgePool::kAny;
  if (v == "fringe") return core::EdgePool::kFringe;
  throw Error(where(file, n) + ": key '" + key + "' must be 'any' or 'fringe' (got '" + v + "')");
}

/// A sensor/grid reference: a preset name stays as is; a YAML file is made absolute.
std::string settingsRef(const fs::path& file, const YAML::Node& map, const char* key, const fs::path& base,
                        std::string value) {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) return value;
  value = n.as<std::string>();
  const fs::path p(value);
  if (p.extension() == ".yaml" || p.extension() == ".yml") return existingFile(file, n, key, base).string();
  return value;
}

void parseNetwork(const fs::path& file, const YAML::Node& n, const fs::path& base, core::NetworkConfig& net) {
  checkKeys(file, n, "network",
            {"type", "file", "nodes", "edges", "connections", "grid", "spider", "random", "lanes", "speed", "perturb_z",
             "sidewalks", "crossings", "bike_lanes", "traffic_lights", "roundabouts", "extra_args"});
  if (!n.IsMap()) throw Error(where(file, n) + ": 'network' must be a mapping");
  const YAML::Node type = n["type"];
  if (!type.IsDefined()) throw Error(where(file, n) + ": 'network' needs a 'type' (grid, spider, random, plain, file)");
  bool known = false;
  for (const auto& [k, name] : kNetworkNames) {
    if (type.as<std::string>() == name) {
      net.kind = k;
      known = true;
    }
  }
  if (!known) {
    throw Error(where(file, type) + ": key 'type' has an unknown network type '" + type.Scalar() +
                "' (allowed: grid, spider, random, plain, file)");
  }
  if (net.kind == core::NetworkKind::kFile) {
    if (!n["file"].IsDefined()) throw Error(where(file, n) + ": network type 'file' needs key 'file'");
    net.file = existingFile(file, n["file"], "file", base);
  }
  if (net.kind == core::NetworkKind::kPlain) {
    if (!n["nodes"].IsDefined() || !n["edges"].IsDefined()) {
      throw Error(where(file, n) + ": network type 'plain' needs keys 'nodes' and 'edges'");
    }
    net.nodes = existingFile(file, n["nodes"], "nodes", base);
    net.edges = existingFile(file, n["edges"], "edges", base);
    if (n["connections"].IsDefined()) net.connections = existingFile(file, n["connections"], "connections", base);
  }
  if (const YAML::Node g = n["grid"]; g.IsDefined()) {
    checkKeys(file, g, "network.grid", {"x", "y", "length", "attach_length"});
    readPositive(file, g, "x", net.grid_x);
    readPositive(file, g, "y", net.grid_y);
    readPositive(file, g, "length", net.grid_length);
    readPositive(file, g, "attach_length", net.attach_length, true);
  }
  if (const YAML::Node s = n["spider"]; s.IsDefined()) {
    checkKeys(file, s, "network.spider", {"arms", "circles", "radius"});
    readPositive(file, s, "arms", net.spider_arms);
    readPositive(file, s, "circles", net.spider_circles);
    readPositive(file, s, "radius", net.spider_radius);
  }
  if (const YAML::Node r = n["random"]; r.IsDefined()) {
    checkKeys(file, r, "network.random", {"iterations"});
    readPositive(file, r, "iterations", net.random_iterations);
  }
  readPositive(file, n, "lanes", net.lanes);
  readPositive(file, n, "speed", net.speed);
  readPositive(file, n, "perturb_z", net.perturb_z, true);
  read(file, n, "sidewalks", net.sidewalks);
  read(file, n, "crossings", net.crossings);
  read(file, n, "bike_lanes", net.bike_lanes);
  read(file, n, "traffic_lights", net.traffic_lights);
  read(file, n, "roundabouts", net.roundabouts);
  net.extra_args = stringList(file, n, "extra_args");
}

void parseDemand(const fs::path& file, const YAML::Node& n, const fs::path& base, core::DemandConfig& demand) {
  checkKeys(file, n, "demand", {"flows", "route_files", "additional_files"});
  if (const YAML::Node flows = n["flows"]; flows.IsDefined() && !flows.IsNull()) {
    if (!flows.IsSequence()) throw Error(where(file, flows) + ": 'demand.flows' must be a list");
    for (const auto& f : flows) {
      checkKeys(file, f, "demand.flows[]", {"class", "rate", "origins", "destinations", "from", "to", "begin", "end"});
      core::FlowConfig flow;
      if (!f["class"].IsDefined()) throw Error(where(file, f) + ": a flow needs a 'class'");
      flow.cls = demandClass(file, f["class"], "class");
      readPositive(file, f, "rate", flow.rate);
      flow.origins = edgePool(file, f, "origins");
      flow.destinations = edgePool(file, f, "destinations");
      flow.from = stringList(file, f, "from");
      flow.to = stringList(file, f, "to");
      readPositive(file, f, "begin", flow.begin, true);
      read(file, f, "end", flow.end);
      if (flow.end >= 0 && flow.end <= flow.begin) {
        throw Error(where(file, f["end"]) + ": key 'end' must be after 'begin' (or < 0 for the whole run)");
      }
      demand.flows.push_back(flow);
    }
  }
  for (const char* key : {"route_files", "additional_files"}) {
    const YAML::Node l = n[key];
    if (!l.IsDefined() || l.IsNull()) continue;
    if (!l.IsSequence()) throw Error(where(file, l) + ": key '" + key + "' must be a list of files");
    for (const auto& e : l) {
      (std::string(key) == "route_files" ? demand.route_files : demand.additional_files)
          .push_back(existingFile(file, e, key, base));
    }
  }
}

void parseEgo(const fs::path& file, const YAML::Node& n, core::EgoConfig& ego) {
  if (n.IsScalar()) {
    if (n.Scalar() == "auto") {
      ego.mode = core::EgoMode::kAuto;
      return;
    }
    throw Error(where(file, n) + ": key 'ego' must be 'auto', {id: ...} or {route: [...]} (got '" + n.Scalar() + "')");
  }
  checkKeys(file, n, "ego", {"id", "route", "class", "depart"});
  if (n["id"].IsDefined() == n["route"].IsDefined()) {
    throw Error(where(file, n) + ": 'ego' needs exactly one of 'id' or 'route'");
  }
  if (n["id"].IsDefined()) {
    ego.mode = core::EgoMode::kId;
    ego.id = n["id"].as<std::string>();
    if (ego.id.empty()) throw Error(where(file, n["id"]) + ": key 'id' is empty");
  } else {
    ego.mode = core::EgoMode::kRoute;
    ego.route = stringList(file, n, "route");
    if (ego.route.empty()) throw Error(where(file, n["route"]) + ": key 'route' needs at least one edge");
  }
  if (n["class"].IsDefined()) {
    ego.cls = demandClass(file, n["class"], "class");
    if (ego.cls == core::DemandClass::kPedestrian) {
      throw Error(where(file, n["class"]) + ": key 'class': the ego must be a vehicle, not a pedestrian");
    }
  }
  read(file, n, "depart", ego.depart);
}

}  // namespace

std::string_view demandClassName(core::DemandClass c) {
  for (const auto& [k, name] : kDemandNames) {
    if (k == c) return name;
  }
  return "car";
}

std::optional<core::DemandClass> demandClassFromName(std::string_view name) {
  for (const auto& [k, n] : kDemandNames) {
    if (name == n) return k;
  }
  return std::nullopt;
}

std::string_view networkKindName(core::NetworkKind k) {
  for (const auto& [kind, name] : kNetworkNames) {
    if (kind == k) return name;
  }
  return "grid";
}

core::ScenarioConfig loadScenarioYaml(const fs::path& file) {
  const YAML::Node root = loadYamlFile(file);
  if (!root.IsMap()) throw Error(file.string() + ": a scenario file must be a YAML mapping");
  checkKeys(file, root, "scenario",
            {"name", "description", "seed", "begin", "warmup", "duration", "max_ego_wait", "sensor", "grid", "network",
             "demand", "ego", "sumocfg", "sumo_args"});
  std::error_code ec;
  const fs::path base = fs::absolute(file, ec).parent_path();
  core::ScenarioConfig cfg;
  cfg.source = fs::absolute(file, ec).lexically_normal();
  cfg.name = file.stem().string();
  read(file, root, "name", cfg.name);
  read(file, root, "description", cfg.description);
  if (const YAML::Node s = root["seed"]; s.IsDefined()) {
    long long seed = 0;
    read(file, root, "seed", seed);
    if (seed < 0) throw Error(where(file, s) + ": key 'seed' must be >= 0 (got " + s.Scalar() + ")");
    cfg.seed = static_cast<std::uint64_t>(seed);
  }
  readPositive(file, root, "begin", cfg.begin, true);
  readPositive(file, root, "warmup", cfg.warmup, true);
  readPositive(file, root, "duration", cfg.duration);
  readPositive(file, root, "max_ego_wait", cfg.max_ego_wait, true);
  cfg.sensor = settingsRef(file, root, "sensor", base, cfg.sensor);
  cfg.grid = settingsRef(file, root, "grid", base, cfg.grid);
  cfg.sumo_args = stringList(file, root, "sumo_args");

  if (root["sumocfg"].IsDefined()) {
    if (root["network"].IsDefined() || root["demand"].IsDefined()) {
      throw Error(where(file, root["sumocfg"]) +
                  ": key 'sumocfg' excludes 'network' and 'demand' (the .sumocfg has them)");
    }
    cfg.sumocfg = existingFile(file, root["sumocfg"], "sumocfg", base);
  } else {
    if (!root["network"].IsDefined()) throw Error(file.string() + ": a scenario needs 'network' (or 'sumocfg')");
    parseNetwork(file, root["network"], base, cfg.network);
    if (root["demand"].IsDefined()) parseDemand(file, root["demand"], base, cfg.demand);
    if (cfg.demand.flows.empty() && cfg.demand.route_files.empty()) {
      throw Error(file.string() + ": the scenario has no demand (add 'demand.flows' or 'demand.route_files')");
    }
  }
  if (root["ego"].IsDefined()) parseEgo(file, root["ego"], cfg.ego);
  return cfg;
}

std::optional<double> sumocfgStepLength(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  static const std::regex re(R"re(<\s*step-length\s+value\s*=\s*"([^"]*)")re");
  std::smatch m;
  const std::string text = ss.str();
  if (!std::regex_search(text, m, re)) return std::nullopt;
  try {
    return std::stod(m[1].str());
  } catch (const std::exception&) {
    throw Error(file.string() + ": step-length '" + m[1].str() + "' is not a number");
  }
}

core::ScenarioConfig scenarioFromSumocfg(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw Error(file.string() + ": SUMO configuration not found");
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  if (ss.str().find("<configuration") == std::string::npos &&
      ss.str().find("<sumoConfiguration") == std::string::npos) {
    throw Error(file.string() + ": not a SUMO configuration (no <configuration> element)");
  }
  core::ScenarioConfig cfg;
  cfg.source = fs::absolute(file, ec).lexically_normal();
  cfg.sumocfg = cfg.source;
  cfg.name = file.stem().string();
  cfg.warmup = 0.0;
  cfg.ego.mode = core::EgoMode::kAuto;
  return cfg;
}

core::ScenarioConfig loadScenario(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw Error(file.string() + ": scenario file not found");
  if (file.extension() == ".sumocfg") return scenarioFromSumocfg(file);
  return loadScenarioYaml(file);
}

void checkScenarioSettings(const core::ScenarioConfig& cfg) {
  const auto check = [&](const char* key, const auto& resolve, const std::string& ref) {
    try {
      resolve(ref);
    } catch (const Error& e) {
      throw Error(cfg.source.string() + ": key '" + key + "' = '" + ref + "': " + e.what());
    }
  };
  check("sensor", resolveSensorConfig, cfg.sensor);
  check("grid", resolveGridBuilderConfig, cfg.grid);
}

nlohmann::json scenarioToJson(const core::ScenarioConfig& c) {
  using nlohmann::json;
  json j;
  j["name"] = c.name;
  j["description"] = c.description;
  j["source"] = c.source.string();
  j["seed"] = c.seed;
  j["begin"] = c.begin;
  j["warmup"] = c.warmup;
  j["duration"] = c.duration;
  j["step_length"] = c.step_length;
  j["max_ego_wait"] = c.max_ego_wait;
  j["sensor"] = c.sensor;
  j["grid"] = c.grid;
  j["sumo_args"] = c.sumo_args;
  if (!c.sumocfg.empty()) {
    j["sumocfg"] = c.sumocfg.string();
  } else {
    const auto& n = c.network;
    json net{{"type", networkKindName(n.kind)},
             {"lanes", n.lanes},
             {"speed", n.speed},
             {"perturb_z", n.perturb_z},
             {"sidewalks", n.sidewalks},
             {"crossings", n.crossings},
             {"bike_lanes", n.bike_lanes},
             {"traffic_lights", n.traffic_lights},
             {"roundabouts", n.roundabouts},
             {"extra_args", n.extra_args}};
    switch (n.kind) {
      case core::NetworkKind::kFile:
        net["file"] = n.file.string();
        break;
      case core::NetworkKind::kPlain:
        net["nodes"] = n.nodes.string();
        net["edges"] = n.edges.string();
        if (!n.connections.empty()) net["connections"] = n.connections.string();
        break;
      case core::NetworkKind::kGrid:
        net["grid"] = {{"x", n.grid_x}, {"y", n.grid_y}, {"length", n.grid_length}, {"attach_length", n.attach_length}};
        break;
      case core::NetworkKind::kSpider:
        net["spider"] = {{"arms", n.spider_arms}, {"circles", n.spider_circles}, {"radius", n.spider_radius}};
        break;
      case core::NetworkKind::kRandom:
        net["random"] = {{"iterations", n.random_iterations}};
        break;
    }
    j["network"] = net;
    json flows = json::array();
    for (const auto& f : c.demand.flows) {
      flows.push_back({{"class", demandClassName(f.cls)},
                       {"rate", f.rate},
                       {"origins", f.origins == core::EdgePool::kFringe ? "fringe" : "any"},
                       {"destinations", f.destinations == core::EdgePool::kFringe ? "fringe" : "any"},
                       {"from", f.from},
                       {"to", f.to},
                       {"begin", f.begin},
                       {"end", f.end}});
    }
    json routes = json::array(), adds = json::array();
    for (const auto& p : c.demand.route_files) routes.push_back(p.string());
    for (const auto& p : c.demand.additional_files) adds.push_back(p.string());
    j["demand"] = {{"flows", flows}, {"route_files", routes}, {"additional_files", adds}};
  }
  switch (c.ego.mode) {
    case core::EgoMode::kAuto:
      j["ego"] = "auto";
      break;
    case core::EgoMode::kId:
      j["ego"] = {{"id", c.ego.id}};
      break;
    case core::EgoMode::kRoute:
      j["ego"] = {{"route", c.ego.route}, {"class", demandClassName(c.ego.cls)}, {"depart", c.ego.depart}};
      break;
  }
  return j;
}

}  // namespace ogm::io
