#pragma once
// One libsumo simulation (libsumo is a process-wide singleton and not thread-safe: one
// Simulation per process, one thread). Steps at 0.1 s; fills core::WorldState from
// subscriptions and core::RoadGeometry from the loaded network. No libsumo in this header.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/config/scenario.hpp"
#include "core/road_geometry.hpp"
#include "core/world_state.hpp"

namespace ogm::sim {

/// What the harness knows about the started simulation (for summaries and logs).
struct SimulationInfo {
  std::filesystem::path network;           ///< the .net.xml loaded (cached file for generated nets)
  std::vector<std::string> command;        ///< the SUMO command line used
  int generated_vehicles = 0;              ///< vehicles inserted by the demand generator
  int generated_persons = 0;               ///< persons inserted by the demand generator
  std::vector<int> generated_per_flow;     ///< agents inserted by each demand flow
  std::vector<int> unrouted_per_flow;      ///< draws of each flow dropped (no route in 20 tries)
  std::vector<std::string> warnings;       ///< harness warnings (e.g. step length overridden)
  std::vector<std::string> sumo_messages;  ///< what SUMO printed while loading (warnings)
};

class Simulation {
 public:
  static constexpr double kStepLength = 0.1;  ///< [s], always (10 Hz)

  /// Builds (or fetches from the cache) the network, starts SUMO at the scenario's begin
  /// time and inserts the generated demand. A `.sumocfg` scenario starts SUMO on the file,
  /// overriding only the step length (a warning in info().warnings if the file says
  /// otherwise). Throws core::Error for a second simulation in the process, for a missing
  /// or malformed network, and for SUMO's own errors (with SUMO's first error line).
  explicit Simulation(const core::ScenarioConfig& cfg);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Advance one 0.1 s step. Throws core::Error on SUMO errors.
  void step();
  /// Advance until time() >= t (no step if already there).
  void stepUntil(double t);
  /// Current simulation time [s].
  double time() const;

  /// Every vehicle and walking person now in the network, sorted by id, as boxes
  /// (box centre, ground height under it, yaw CCW from east). `step` is the number of
  /// steps since setEgo() (or since the start if no ego was set).
  core::WorldState state();

  /// The static world: lanes (road, bike lane, sidewalk, crossing, walking area), junction
  /// polygons with their traffic-light flag, polygons and POIs of additional files.
  /// Built on the first call, then cached.
  const core::RoadGeometry& roadGeometry();

  /// Pick the ego as the scenario says (auto, by id, or the harness's route vehicle),
  /// stepping up to cfg.max_ego_wait seconds for it to appear. `frames` is how long it must
  /// stay (auto only picks a car that cannot leave within that time). Throws core::Error
  /// listing candidates if the id never appears or no car qualifies.
  std::string chooseEgo(const core::EgoConfig& ego, int frames);
  /// Make `id` the ego (instance 1); restarts the step counter of state().
  void setEgo(const std::string& id);
  const std::string& egoId() const;
  /// Whether a vehicle `id` is in the network now.
  bool hasVehicle(const std::string& id) const;
  /// Up to `n` passenger-car ids in the network now, sorted (for error messages).
  std::vector<std::string> vehicleIds(std::size_t n) const;

  /// Insert a vehicle of class `cls` on `edges` (two disconnected edges are routed), at
  /// `depart` [s] (< 0: now), `depart_pos` [m] along the first edge (< 0: SUMO's "base"),
  /// `depart_speed` [m/s] (< 0: "max"). Throws core::Error on an unknown edge / no route.
  void addVehicle(const std::string& id, const std::vector<std::string>& edges, core::DemandClass cls,
                  double depart = -1.0, double depart_pos = -1.0, double depart_speed = -1.0);

  const SimulationInfo& info() const;
  const core::ScenarioConfig& config() const;

  /// Whether a Simulation exists in this process.
  static bool active();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ogm::sim
