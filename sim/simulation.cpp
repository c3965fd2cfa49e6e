#include "sim/simulation.hpp"

#include <libsumo/libsumo.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"
#include "core/pose.hpp"
#include "io/scenario_yaml.hpp"
#include "sim/agent_classes.hpp"
#include "sim/network.hpp"
#include "sim/rng.hpp"

namespace ogm::sim {
namespace fs = std::filesystem;
using core::Error;

namespace {

bool g_active = false;

/// Collects what SUMO writes to file descriptor 2 (its "Error: ..." lines) into an anonymous
/// temporary file while a libsumo call runs, so SUMO's messages become part of our one-line
/// errors instead of stray output. Only redirected inside Redirect's scope.
class StderrSink {
 public:
  StderrSink() : file_(std::tmpfile()) {}
  ~StderrSink() {
    if (file_) std::fclose(file_);
  }
  StderrSink(const StderrSink&) = delete;
  StderrSink& operator=(const StderrSink&) = delete;

  /// Everything written since the last drain (and forget it).
  std::string drain() {
    if (!file_) return {};
    const int fd = ::fileno(file_);
    struct stat st {};
    if (::fstat(fd, &st) != 0 || st.st_size == 0) return {};
    std::string text(static_cast<std::size_t>(st.st_size), '\0');
    const ssize_t n = ::pread(fd, text.data(), text.size(), 0);
    text.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    if (::ftruncate(fd, 0) == 0) ::lseek(fd, 0, SEEK_SET);
    return text;
  }

  /// fd 2 goes to the sink while alive (nests: only the outermost redirects).
  class Redirect {
   public:
    explicit Redirect(StderrSink& s) : sink_(s) {
      if (!sink_.file_ || sink_.depth_++ > 0) return;
      std::fflush(stderr);
      saved_ = ::dup(2);
      if (saved_ >= 0) ::dup2(::fileno(sink_.file_), 2);
    }
    ~Redirect() {
      if (!sink_.file_) return;
      --sink_.depth_;
      if (saved_ >= 0) {
        std::fflush(stderr);
        ::dup2(saved_, 2);
        ::close(saved_);
      }
    }
    Redirect(const Redirect&) = delete;
    Redirect& operator=(const Redirect&) = delete;

   private:
    StderrSink& sink_;
    int saved_ = -1;
  };

 private:
  std::FILE* file_ = nullptr;
  int depth_ = 0;
};

/// SUMO's first "Error: ..." line (with its "In file" detail), else the first line.
std::string sumoError(const std::string& captured) {
  std::istringstream in(captured);
  std::string line, err;
  while (std::getline(in, line)) {
    if (line.rfind("Error:", 0) == 0) {
      err = line.substr(6);
      while (!err.empty() && err.front() == ' ') err.erase(err.begin());
      std::string next;
      if (std::getline(in, next) && next.find("In file") != std::string::npos) {
        err += " (" + next.substr(next.find_first_not_of(' ')) + ")";
      }
      return err;
    }
  }
  return {};
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

std::string fmtTime(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", t);
  return buf;
}

std::string fmtNum(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", t);
  return buf;
}

const std::vector<int> kVehicleVars = {libsumo::VAR_POSITION3D, libsumo::VAR_ANGLE, libsumo::VAR_SPEED,
                                       libsumo::VAR_SLOPE};
const std::vector<int> kPersonVars = {libsumo::VAR_POSITION3D, libsumo::VAR_ANGLE, libsumo::VAR_SPEED,
                                      libsumo::VAR_VEHICLE};

double resDouble(const libsumo::TraCIResults& r, int var) {
  const auto it = r.find(var);
  if (it == r.end()) return 0.0;
  const auto* d = dynamic_cast<const libsumo::TraCIDouble*>(it->second.get());
  return d ? d->value : 0.0;
}

const libsumo::TraCIPosition* resPos(const libsumo::TraCIResults& r, int var) {
  const auto it = r.find(var);
  if (it == r.end()) return nullptr;
  return dynamic_cast<const libsumo::TraCIPosition*>(it->second.get());
}

std::string resString(const libsumo::TraCIResults& r, int var) {
  const auto it = r.find(var);
  if (it == r.end()) return {};
  const auto* s = dynamic_cast<const libsumo::TraCIString*>(it->second.get());
  return s ? s->value : std::string();
}

const char* vclassOf(core::DemandClass c) {
  switch (c) {
    case core::DemandClass::kCar:
      return "passenger";
    case core::DemandClass::kTruck:
      return "truck";
    case core::DemandClass::kBus:
      return "bus";
    case core::DemandClass::kDelivery:
      return "delivery";
    case core::DemandClass::kMotorcycle:
      return "motorcycle";
    case core::DemandClass::kBicycle:
      return "bicycle";
    case core::DemandClass::kPedestrian:
      return "pedestrian";
  }
  return "passenger";
}

bool isInternal(const std::string& id) { return !id.empty() && id.front() == ':'; }

/// ":J_c0_0" -> crossing, ":J_w1_0" -> walking area (SUMO's naming of these lanes).
bool internalOfKind(const std::string& lane, char kind) {
  if (!isInternal(lane)) return false;
  const auto last = lane.rfind('_');
  if (last == std::string::npos || last == 0) return false;
  const auto prev = lane.rfind('_', last - 1);
  if (prev == std::string::npos || prev + 2 > last) return false;
  if (lane[prev + 1] != kind) return false;
  for (auto i = prev + 2; i < last; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(lane[i]))) return false;
  }
  return prev + 2 < last;
}

/// Junction id of an internal lane ":J_3_0" (strip ':' and the last two '_' parts).
std::string junctionOfInternal(const std::string& lane) {
  if (!isInternal(lane)) return {};
  auto s = lane.substr(1);
  for (int i = 0; i < 2; ++i) {
    const auto p = s.rfind('_');
    if (p == std::string::npos) return {};
    s.resize(p);
  }
  return s;
}

struct StaticInfo {
  AgentKind kind;
  std::string type;
  double length = 0, width = 0, height = 0;
  bool person = false;
  std::uint32_t instance = 0;
};

struct EdgeInfo {
  double length = 0.0;                 ///< first lane's length [m]
  std::set<std::string> allowed;       ///< union of the lanes' allowed classes
  std::set<std::string> preds, succs;  ///< connected edges (non-internal)
  Eigen::Vector2d start = Eigen::Vector2d::Zero(), end = Eigen::Vector2d::Zero();  ///< lane 0 ends [m]
  bool has_in = false, has_out = false;  ///< a connection from/to an edge other than its reverse
};

}  // namespace

struct Simulation::Impl {
  core::ScenarioConfig cfg;
  SimulationInfo info;
  StderrSink capture;
  bool started = false;
  std::unordered_map<std::string, StaticInfo> known;
  std::uint32_t next_instance = 2;  // 1 is the ego's
  std::string ego;
  int steps = 0;
  std::optional<core::RoadGeometry> road;
  std::map<std::string, EdgeInfo> edges;  // non-internal edges, sorted
  double max_lane_speed = 0.0;
  std::map<core::DemandClass, std::string> types;

  /// Run a libsumo call; SUMO's exceptions become core::Error with SUMO's own message.
  template <typename F>
  auto guard(const std::string& what, F&& f) -> decltype(f()) {
    StderrSink::Redirect redirect(capture);
    try {
      return f();
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      const std::string captured = capture.drain();
      std::string msg = sumoError(captured);
      if (msg.empty()) msg = e.what();
      throw Error("Simulation::" + what + " : SUMO: " + msg);
    }
  }

  void keepMessages() {
    const std::string text = capture.drain();
    if (text.empty()) return;
    for (auto& l : lines(text)) {
      if (info.sumo_messages.size() < 200) info.sumo_messages.push_back(std::move(l));
    }
  }

  void scanNetwork() {
    for (const auto& lane : libsumo::Lane::getIDList()) {
      const std::string edge = libsumo::Lane::getEdgeID(lane);
      max_lane_speed = std::max(max_lane_speed, libsumo::Lane::getMaxSpeed(lane));
      if (isInternal(edge)) continue;
      auto& e = edges[edge];
      if (e.length == 0.0) {
        e.length = libsumo::Lane::getLength(lane);
        const auto shape = libsumo::Lane::getShape(lane);
        if (!shape.value.empty()) {
          e.start = {shape.value.front().x, shape.value.front().y};
          e.end = {shape.value.back().x, shape.value.back().y};
        }
      }
      for (auto& a : libsumo::Lane::getAllowed(lane)) e.allowed.insert(a);
      for (const auto& link : libsumo::Lane::getLinks(lane)) {
        const std::string to = link.approachedLane.empty() ? "" : libsumo::Lane::getEdgeID(link.approachedLane);
        if (to.empty() || isInternal(to) || to == edge) continue;
        e.succs.insert(to);
        edges[to].preds.insert(edge);
      }
    }
    // Fringe: an edge entered only from its own reverse edge (a dead-end turnaround) is an
    // origin at the network's border; one left only into its reverse is a destination.
    auto reverse = [&](const EdgeInfo& a, const EdgeInfo& b) {
      return (a.start - b.end).norm() < 25.0 && (a.end - b.start).norm() < 25.0;
    };
    for (auto& [id, e] : edges) {
      for (const auto& p : e.preds) e.has_in = e.has_in || !reverse(e, edges[p]);
      for (const auto& q : e.succs) e.has_out = e.has_out || !reverse(e, edges[q]);
    }
  }

  std::string typeFor(core::DemandClass c) {
    if (auto it = types.find(c); it != types.end()) return it->second;
    const std::string id = "ogm_" + std::string(io::demandClassName(c));
    struct P {
      const char* base;
      double length, width, height, max_speed, accel, decel;
      const char* shape;
    };
    // Sizes and dynamics after SUMO's vClass defaults (sumo.dlr.de "Vehicle Type Parameter Defaults").
    P p{"DEFAULT_VEHTYPE", 0, 0, 0, 0, 0, 0, ""};
    switch (c) {
      case core::DemandClass::kCar:
        break;
      case core::DemandClass::kTruck:
        p = {"DEFAULT_VEHTYPE", 7.1, 2.4, 2.4, 25.0, 1.3, 4.0, "truck"};
        break;
      case core::DemandClass::kBus:
        p = {"DEFAULT_VEHTYPE", 12.0, 2.5, 3.4, 22.2, 1.2, 4.0, "bus"};
        break;
      case core::DemandClass::kDelivery:
        p = {"DEFAULT_VEHTYPE", 6.5, 2.16, 2.86, 27.8, 2.0, 4.5, "delivery"};
        break;
      case core::DemandClass::kMotorcycle:
        p = {"DEFAULT_VEHTYPE", 2.2, 0.9, 1.5, 33.3, 6.0, 10.0, "motorcycle"};
        break;
      case core::DemandClass::kBicycle:
        p.base = "DEFAULT_BIKETYPE";
        break;
      case core::DemandClass::kPedestrian:
        p.base = "DEFAULT_PEDTYPE";
        break;
    }
    libsumo::VehicleType::copy(p.base, id);
    if (p.length > 0) {
      libsumo::VehicleType::setVehicleClass(id, vclassOf(c));
      libsumo::VehicleType::setLength(id, p.length);
      libsumo::VehicleType::setWidth(id, p.width);
      libsumo::VehicleType::setHeight(id, p.height);
      libsumo::VehicleType::setMaxSpeed(id, p.max_speed);
      libsumo::VehicleType::setAccel(id, p.accel);
      libsumo::VehicleType::setDecel(id, p.decel);
      libsumo::VehicleType::setShapeClass(id, p.shape);
    }
    types[c] = id;
    return id;
  }

  std::vector<std::string> pool(const std::vector<std::string>& explicit_edges, core::EdgePool kind, bool origin,
                                const char* vclass, const char* key) {
    std::vector<std::string> out;
    if (!explicit_edges.empty()) {
      for (const auto& e : explicit_edges) {
        if (!edges.count(e)) {
          throw Error("Simulation : " + cfg.source.string() + ": demand flow '" + key + "' edge '" + e +
                      "' is not in the network");
        }
        out.push_back(e);
      }
      return out;
    }
    for (const auto& [id, e] : edges) {
      if (!e.allowed.count(vclass)) continue;
      if (kind == core::EdgePool::kFringe && (origin ? e.has_in : e.has_out)) continue;
      out.push_back(id);
    }
    return out;
  }

  /// Poisson flows with origins/destinations from the seeded RNG; routes from SUMO's router.
  void generateDemand() {
    const double horizon = cfg.begin + cfg.warmup + cfg.duration + cfg.max_ego_wait;
    info.generated_per_flow.assign(cfg.demand.flows.size(), 0);
    info.unrouted_per_flow.assign(cfg.demand.flows.size(), 0);
    for (std::size_t fi = 0; fi < cfg.demand.flows.size(); ++fi) {
      const auto& f = cfg.demand.flows[fi];
      const char* vclass = vclassOf(f.cls);
      const std::string type = typeFor(f.cls);
      const auto from = pool(f.from, f.origins, true, vclass, "from");
      const auto to = pool(f.to, f.destinations, false, vclass, "to");
      const std::string cname(io::demandClassName(f.cls));
      if (from.empty() || to.empty()) {
        throw Error("Simulation : " + cfg.source.string() + ": flow " + std::to_string(fi) + " (" + cname +
                    "): the network has no " + (from.empty() ? "origin" : "destination") + " edge allowing " + vclass +
                    (f.cls == core::DemandClass::kPedestrian ? " (enable network.sidewalks)" : ""));
      }
      Rng rng(Rng::derive(cfg.seed, fi));
      const double end = f.end < 0 ? horizon : std::min(horizon, cfg.begin + f.end);
      double t = cfg.begin + f.begin;
      int k = 0;
      const bool person = f.cls == core::DemandClass::kPedestrian;
      while (true) {
        t += rng.exponential(f.rate / 3600.0);
        if (t >= end) break;
        const double depart = std::round(t * 10.0) / 10.0;
        const std::string id = cname + "." + std::to_string(fi) + "." + std::to_string(k++);
        bool added = false;
        for (int attempt = 0; attempt < 20 && !added; ++attempt) {
          const std::string& o = from[rng.index(from.size())];
          const std::string& d = to[rng.index(to.size())];
          if (o == d && !(from.size() == 1 && to.size() == 1)) continue;
          if (person) {
            const double len = edges[o].length;
            const double pos = rng.uniform(0.0, len);
            const double arrival = rng.uniform(0.0, edges[d].length);
            const auto stages =
                libsumo::Simulation::findIntermodalRoute(o, d, "", depart, 0, -1., -1., pos, arrival, 0., type);
            std::vector<std::string> walk;
            for (const auto& s : stages) walk.insert(walk.end(), s.edges.begin(), s.edges.end());
            if (walk.empty()) continue;
            libsumo::Person::add(id, o, pos, depart, type);
            libsumo::Person::appendWalkingStage(id, walk, arrival);
            ++info.generated_persons;
            added = true;
          } else {
            const auto route = libsumo::Simulation::findRoute(o, d, type, depart);
            if (route.edges.empty()) continue;
            libsumo::Route::add("r." + id, route.edges);
            libsumo::Vehicle::add(id, "r." + id, type, fmtTime(depart), "best", "base", "max");
            ++info.generated_vehicles;
            added = true;
          }
        }
        ++(added ? info.generated_per_flow : info.unrouted_per_flow)[fi];
      }
    }
  }

  void subscribeDeparted() {
    for (const auto& id : libsumo::Simulation::getDepartedIDList()) libsumo::Vehicle::subscribe(id, kVehicleVars);
    for (const auto& id : libsumo::Simulation::getDepartedPersonIDList()) libsumo::Person::subscribe(id, kPersonVars);
  }

  StaticInfo& staticInfo(const std::string& id, bool person) {
    auto it = known.find(id);
    if (it != known.end()) return it->second;
    StaticInfo s;
    s.person = person;
    if (person) {
      s.type = libsumo::Person::getTypeID(id);
      s.length = libsumo::Person::getLength(id);
      s.width = libsumo::Person::getWidth(id);
      s.height = libsumo::Person::getHeight(id);
      s.kind = personKind();
    } else {
      s.type = libsumo::Vehicle::getTypeID(id);
      s.length = libsumo::Vehicle::getLength(id);
      s.width = libsumo::Vehicle::getWidth(id);
      s.height = libsumo::Vehicle::getHeight(id);
      s.kind = classifyVehicle(libsumo::Vehicle::getVehicleClass(id), s.length, s.width);
    }
    return known.emplace(id, std::move(s)).first->second;
  }

  double remainingRoute(const std::string& id) {
    const auto route = libsumo::Vehicle::getRoute(id);
    const int idx = libsumo::Vehicle::getRouteIndex(id);
    if (idx < 0) return 0.0;
    double d = 0.0;
    for (std::size_t i = static_cast<std::size_t>(idx); i < route.size(); ++i) {
      auto it = edges.find(route[i]);
      d += it == edges.end() ? 0.0 : it->second.length;
    }
    return d - libsumo::Vehicle::getLanePosition(id);
  }

  std::vector<std::string> candidates(std::size_t n) {
    std::vector<std::string> ids;
    for (const auto& id : libsumo::Vehicle::getIDList()) {
      if (libsumo::Vehicle::getVehicleClass(id) == "passenger") ids.push_back(id);
    }
    if (ids.empty()) ids = libsumo::Vehicle::getIDList();
    std::sort(ids.begin(), ids.end());
    if (ids.size() > n) ids.resize(n);
    return ids;
  }

  std::string candidateList(std::size_t n) {
    const auto c = candidates(n);
    if (c.empty()) return "no vehicle is in the network at t=" + fmtNum(libsumo::Simulation::getTime()) + " s";
    std::string s = "vehicles present: ";
    for (std::size_t i = 0; i < c.size(); ++i) s += (i ? ", " : "") + c[i];
    const auto total = libsumo::Vehicle::getIDCount();
    if (static_cast<std::size_t>(total) > c.size()) s += ", ... (" + std::to_string(total) + " in all)";
    return s;
  }

  void doStep() {
    libsumo::Simulation::step();
    subscribeDeparted();
    keepMessages();
    ++steps;
  }
};

Simulation::Simulation(const core::ScenarioConfig& cfg) {
  if (g_active) throw Error("Simulation : only one simulation per process (libsumo is a singleton)");
  impl_ = std::make_unique<Impl>();
  auto& I = *impl_;
  I.cfg = cfg;
  I.cfg.step_length = kStepLength;
  std::vector<std::string> cmd{"sumo"};
  if (!cfg.sumocfg.empty()) {
    if (const auto sl = io::sumocfgStepLength(cfg.sumocfg); sl && std::abs(*sl - kStepLength) > 1e-9) {
      I.info.warnings.push_back(cfg.sumocfg.string() + " sets step-length " + fmtNum(*sl) +
                                " s; the harness steps at 0.1 s (10 Hz)");
    }
    cmd.insert(cmd.end(), {"-c", cfg.sumocfg.string()});
  } else {
    I.info.network = buildNetwork(cfg.network, cfg.seed);
    cmd.insert(cmd.end(),
               {"-n", I.info.network.string(), "--begin", fmtTime(cfg.begin), "--seed",
                std::to_string(cfg.seed % 2147483647ULL), "--no-warnings", "true", "--max-depart-delay", "60"});
    auto join = [](const std::vector<fs::path>& files) {
      std::string s;
      for (const auto& f : files) s += (s.empty() ? "" : ",") + f.string();
      return s;
    };
    if (!cfg.demand.route_files.empty()) cmd.insert(cmd.end(), {"-r", join(cfg.demand.route_files)});
    if (!cfg.demand.additional_files.empty()) cmd.insert(cmd.end(), {"-a", join(cfg.demand.additional_files)});
  }
  cmd.insert(cmd.end(), {"--step-length", "0.1", "--xml-validation", "never", "--no-step-log", "true"});
  cmd.insert(cmd.end(), cfg.sumo_args.begin(), cfg.sumo_args.end());
  I.info.command = cmd;

  const std::string input = cfg.sumocfg.empty() ? I.info.network.string() : cfg.sumocfg.string();
  I.guard("Simulation(" + input + ")", [&] {
    libsumo::Simulation::start(cmd);
    return 0;
  });
  g_active = true;
  I.started = true;
  I.keepMessages();
  if (!cfg.sumocfg.empty()) {
    I.cfg.begin = libsumo::Simulation::getCurrentTime() / 1000.0;
    if (I.info.network.empty()) {
      // The configuration names its network; report the first net file SUMO loaded.
      I.info.network = cfg.sumocfg;
    }
  }
  I.guard("Simulation(...)", [&] {
    I.scanNetwork();
    I.generateDemand();
    if (I.cfg.ego.mode == core::EgoMode::kRoute) {
      const double dep = I.cfg.ego.depart < 0 ? std::max(0.0, I.cfg.warmup - 1.0) : I.cfg.ego.depart;
      addVehicle("ego", I.cfg.ego.route, I.cfg.ego.cls, I.cfg.begin + dep);
    }
    return 0;
  });
}

Simulation::~Simulation() {
  if (impl_ && impl_->started) {
    try {
      libsumo::Simulation::close();
    } catch (const std::exception&) {
    }
    g_active = false;
  }
}

bool Simulation::active() { return g_active; }

void Simulation::step() {
  impl_->guard("step()", [&] {
    impl_->doStep();
    return 0;
  });
}

void Simulation::stepUntil(double t) {
  const int target = static_cast<int>(std::llround(t * 1000.0));
  impl_->guard("stepUntil()", [&] {
    while (libsumo::Simulation::getCurrentTime() < target) impl_->doStep();
    return 0;
  });
}

double Simulation::time() const { return libsumo::Simulation::getCurrentTime() / 1000.0; }

core::WorldState Simulation::state() {
  auto& I = *impl_;
  return I.guard("state()", [&] {
    core::WorldState ws;
    ws.step = I.steps;
    ws.time = libsumo::Simulation::getCurrentTime() / 1000.0;
    ws.ego_id = I.ego;
    const auto vehicles = libsumo::Vehicle::getAllSubscriptionResults();
    const auto persons = libsumo::Person::getAllSubscriptionResults();
    ws.agents.reserve(vehicles.size() + persons.size());
    auto add = [&](const std::string& id, const libsumo::TraCIResults& r, bool person) {
      const auto* p = resPos(r, libsumo::VAR_POSITION3D);
      if (!p || p->x < -1e9 || p->y < -1e9) return;                       // teleporting / not on the network
      if (person && !resString(r, libsumo::VAR_VEHICLE).empty()) return;  // riding: inside a vehicle
      StaticInfo& s = I.staticInfo(id, person);
      core::Agent a;
      a.id = id;
      a.cls = s.kind.cls;
      a.shape = s.kind.shape;
      a.sumo_type = person ? "person" : s.type;
      a.length = s.length;
      a.width = s.width;
      a.height = s.height;
      a.yaw = core::yawFromSumoAngle(resDouble(r, libsumo::VAR_ANGLE));
      a.speed = resDouble(r, libsumo::VAR_SPEED);
      // libsumo reports the front bumper; the box centre is half a length behind it
      // (DESIGN.md "Frames"), and its ground height follows the slope of the lane.
      const double half = 0.5 * s.length;
      a.x = p->x - half * std::cos(a.yaw);
      a.y = p->y - half * std::sin(a.yaw);
      const double slope = person ? 0.0 : resDouble(r, libsumo::VAR_SLOPE) * core::kPi / 180.0;
      a.z = p->z - half * std::sin(slope);
      a.is_ego = !I.ego.empty() && id == I.ego;
      ws.agents.push_back(std::move(a));
    };
    for (const auto& [id, r] : vehicles) add(id, r, false);
    for (const auto& [id, r] : persons) add(id, r, true);
    std::sort(ws.agents.begin(), ws.agents.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
    for (auto& a : ws.agents) {
      StaticInfo& s = I.known.at(a.id);
      if (s.instance == 0) s.instance = a.is_ego ? 1u : I.next_instance++;
      a.instance = s.instance;
      if (a.is_ego) {
        ws.ego = a.pose();
        ws.ego_z = a.z;
      }
    }
    return ws;
  });
}

const core::RoadGeometry& Simulation::roadGeometry() {
  auto& I = *impl_;
  if (I.road) return *I.road;
  I.guard("roadGeometry()", [&] {
    core::RoadGeometry g;
    auto vec = [](const libsumo::TraCIPositionVector& v) {
      std::vector<Eigen::Vector3d> out;
      out.reserve(v.value.size());
      for (const auto& p : v.value) out.emplace_back(p.x, p.y, p.z);
      return out;
    };
    for (const auto& id : libsumo::Lane::getIDList()) {
      core::Lane l;
      const bool crossing = internalOfKind(id, 'c');
      const bool walking = internalOfKind(id, 'w');
      if (isInternal(id) && !crossing && !walking) continue;  // inside a junction polygon
      l.id = id;
      l.edge_id = libsumo::Lane::getEdgeID(id);
      l.centre = vec(libsumo::Lane::getShape(id));
      l.width = libsumo::Lane::getWidth(id);
      l.allowed = libsumo::Lane::getAllowed(id);
      const bool ped_only = l.allowed.size() == 1 && l.allowed[0] == "pedestrian";
      const bool bike_only = l.allowed.size() == 1 && l.allowed[0] == "bicycle";
      if (crossing) {
        l.kind = core::LaneKind::kCrossing;
      } else if (walking) {
        l.kind = core::LaneKind::kWalkingArea;
      } else if (ped_only) {
        l.kind = core::LaneKind::kSidewalk;
      } else if (bike_only) {
        l.kind = core::LaneKind::kBikeLane;
      } else {
        l.kind = core::LaneKind::kRoad;
      }
      g.lanes.push_back(std::move(l));
    }
    std::set<std::string> tls_junctions;
    for (const auto& tls : libsumo::TrafficLight::getIDList()) {
      tls_junctions.insert(tls);
      for (const auto& group : libsumo::TrafficLight::getControlledLinks(tls)) {
        for (const auto& link : group) tls_junctions.insert(junctionOfInternal(link.viaLane));
      }
    }
    for (const auto& id : libsumo::Junction::getIDList()) {
      if (isInternal(id)) continue;
      core::Junction j;
      j.id = id;
      j.polygon = vec(libsumo::Junction::getShape(id));
      const auto c = libsumo::Junction::getPosition(id, true);
      j.centre = {c.x, c.y, c.z};
      j.traffic_light = tls_junctions.count(id) > 0;
      g.junctions.push_back(std::move(j));
    }
    static const char* kParamKeys[] = {"height", "building:levels", "levels", "name", "species"};
    for (const auto& id : libsumo::Polygon::getIDList()) {
      core::Polygon p;
      p.id = id;
      p.type = libsumo::Polygon::getType(id);
      p.shape = vec(libsumo::Polygon::getShape(id));
      p.fill = libsumo::Polygon::getFilled(id);
      for (const char* k : kParamKeys) {
        const std::string v = libsumo::Polygon::getParameter(id, k);
        if (!v.empty()) p.params[k] = v;
      }
      g.polygons.push_back(std::move(p));
    }
    for (const auto& id : libsumo::POI::getIDList()) {
      core::Poi p;
      p.id = id;
      p.type = libsumo::POI::getType(id);
      const auto pos = libsumo::POI::getPosition(id, true);
      p.position = {pos.x, pos.y, pos.z};
      for (const char* k : kParamKeys) {
        const std::string v = libsumo::POI::getParameter(id, k);
        if (!v.empty()) p.params[k] = v;
      }
      g.pois.push_back(std::move(p));
    }
    const auto b = libsumo::Simulation::getNetBoundary();
    if (b.value.size() >= 2) {
      g.min = {b.value[0].x, b.value[0].y};
      g.max = {b.value[1].x, b.value[1].y};
    }
    I.road = std::move(g);
    return 0;
  });
  return *I.road;
}

std::string Simulation::chooseEgo(const core::EgoConfig& ego, int frames) {
  auto& I = *impl_;
  const int wait_target =
      libsumo::Simulation::getCurrentTime() + static_cast<int>(std::llround(I.cfg.max_ego_wait * 1000));
  const bool all_known = I.cfg.sumocfg.empty() && I.cfg.demand.route_files.empty();
  if (ego.mode != core::EgoMode::kAuto) {
    const std::string id = ego.mode == core::EgoMode::kRoute ? "ego" : ego.id;
    return I.guard("chooseEgo()", [&] {
      while (true) {
        if (hasVehicle(id)) {
          setEgo(id);
          return id;
        }
        bool loaded = true;
        try {
          libsumo::Vehicle::getTypeID(id);
        } catch (const std::exception&) {
          loaded = false;
        }
        if ((all_known && !loaded) || libsumo::Simulation::getCurrentTime() >= wait_target) {
          throw Error("Simulation::chooseEgo() : ego '" + id + "' " +
                      (loaded ? "did not enter the network within " + fmtNum(I.cfg.max_ego_wait) + " s after warm-up"
                              : "does not exist") +
                      "; " + I.candidateList(5));
        }
        I.doStep();
      }
    });
  }
  // auto: a passenger car whose remaining route is longer than the farthest it could drive
  // in `frames` steps (network speed limit x its speed factor, capped by its top speed), so
  // it cannot arrive before the recording ends; nearest the network's centre wins.
  const auto b = libsumo::Simulation::getNetBoundary();
  const double cx = b.value.size() >= 2 ? 0.5 * (b.value[0].x + b.value[1].x) : 0.0;
  const double cy = b.value.size() >= 2 ? 0.5 * (b.value[0].y + b.value[1].y) : 0.0;
  const double T = frames * kStepLength;
  return I.guard("chooseEgo()", [&] {
    double best_remaining = -1.0;
    std::string best_remaining_id;
    while (true) {
      std::string best;
      double best_d = 0.0;
      for (const auto& id : libsumo::Vehicle::getIDList()) {
        if (libsumo::Vehicle::getVehicleClass(id) != "passenger") continue;
        if (isInternal(libsumo::Vehicle::getRoadID(id))) continue;
        const double vmax =
            std::min(libsumo::Vehicle::getMaxSpeed(id), I.max_lane_speed * libsumo::Vehicle::getSpeedFactor(id));
        const double remaining = I.remainingRoute(id);
        if (remaining > best_remaining) {
          best_remaining = remaining;
          best_remaining_id = id;
        }
        if (remaining < vmax * T + 1.0) continue;
        const auto p = libsumo::Vehicle::getPosition(id);
        const double d = std::hypot(p.x - cx, p.y - cy);
        if (best.empty() || d < best_d - 1e-9 || (std::abs(d - best_d) <= 1e-9 && id < best)) {
          best = id;
          best_d = d;
        }
      }
      if (!best.empty()) {
        setEgo(best);
        return best;
      }
      if (libsumo::Simulation::getCurrentTime() >= wait_target) {
        std::string detail = best_remaining_id.empty() ? "no passenger car entered the network"
                                                       : "the longest remaining route was " + fmtNum(best_remaining) +
                                                             " m ('" + best_remaining_id + "')";
        throw Error("Simulation::chooseEgo() : auto: no passenger car stays for " + std::to_string(frames) +
                    " frames within " + fmtNum(I.cfg.max_ego_wait) + " s after warm-up (" + detail +
                    "); lower --frames or pick one with --ego ID");
      }
      I.doStep();
    }
  });
}

void Simulation::setEgo(const std::string& id) {
  auto& I = *impl_;
  if (!hasVehicle(id))
    throw Error("Simulation::setEgo() : vehicle '" + id + "' is not in the network; " + I.candidateList(5));
  auto it = I.known.find(id);
  if (it != I.known.end() && it->second.instance != 0 && it->second.instance != 1) {
    throw Error("Simulation::setEgo() : '" + id + "' already has instance id " + std::to_string(it->second.instance) +
                " (set the ego before the first state())");
  }
  I.ego = id;
  I.steps = 0;
}

const std::string& Simulation::egoId() const { return impl_->ego; }

bool Simulation::hasVehicle(const std::string& id) const {
  const auto ids = libsumo::Vehicle::getIDList();
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

std::vector<std::string> Simulation::vehicleIds(std::size_t n) const { return impl_->candidates(n); }

void Simulation::addVehicle(const std::string& id, const std::vector<std::string>& edges, core::DemandClass cls,
                            double depart, double depart_pos, double depart_speed) {
  auto& I = *impl_;
  if (cls == core::DemandClass::kPedestrian)
    throw Error("Simulation::addVehicle() : '" + id + "' cannot be a pedestrian");
  if (edges.empty()) throw Error("Simulation::addVehicle() : '" + id + "' needs at least one edge");
  for (const auto& e : edges) {
    if (!I.edges.count(e)) {
      throw Error("Simulation::addVehicle() : route of '" + id + "': edge '" + e + "' is not in the network");
    }
  }
  I.guard("addVehicle()", [&] {
    const std::string type = I.typeFor(cls);
    std::vector<std::string> route = edges;
    if (edges.size() == 2) {
      const auto r = libsumo::Simulation::findRoute(edges[0], edges[1], type);
      if (r.edges.empty()) {
        throw Error("Simulation::addVehicle() : no route for '" + id + "' from '" + edges[0] + "' to '" + edges[1] +
                    "'");
      }
      route = r.edges;
    }
    libsumo::Route::add("r." + id, route);
    libsumo::Vehicle::add(id, "r." + id, type, depart < 0 ? "now" : fmtTime(depart), "best",
                          depart_pos < 0 ? "base" : fmtNum(depart_pos),
                          depart_speed < 0 ? "max" : fmtNum(depart_speed));
    return 0;
  });
}

const SimulationInfo& Simulation::info() const { return impl_->info; }
const core::ScenarioConfig& Simulation::config() const { return impl_->cfg; }

}  // namespace ogm::sim
