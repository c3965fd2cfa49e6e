#pragma once
// Ground-truth traffic at one simulation step: the ego and every agent SUMO drives.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/labels.hpp"
#include "core/pose.hpp"

namespace ogm::core {

/// Agent class as written to tracks.csv and used by evaluation.
enum class AgentClass : std::uint8_t { kCar = 0, kOtherVehicle = 1, kBicyclist = 2, kPedestrian = 3 };
inline constexpr int kNumAgentClasses = 4;
std::string_view agentClassName(AgentClass c);  ///< "car", "other_vehicle", "bicyclist", "pedestrian"

/// One SUMO vehicle or person, as a box. World frame.
struct Agent {
  std::string id;                                  ///< SUMO id
  std::uint32_t instance = 0;                      ///< numeric id, unique within a run (sim assigns in
                                                   ///< order of first appearance; ego = 1; 0 = none)
  AgentClass cls = AgentClass::kCar;               ///< coarse class
  FineClass shape = FineClass::kCar;               ///< mesh/label to use (car, truck, bus, bicyclist, ...)
  std::string sumo_type;                           ///< SUMO vehicle type id (or "person")
  double x = 0.0, y = 0.0;                         ///< box centre [m]
  double z = 0.0;                                  ///< ground height under the box [m]
  double yaw = 0.0;                                ///< heading [rad], CCW from east
  double length = 4.5, width = 1.8, height = 1.5;  ///< box size [m]
  double speed = 0.0;                              ///< [m/s]
  bool is_ego = false;

  Pose2 pose() const { return {x, y, yaw}; }
};

/// Everything the simulator knows at one step.
struct WorldState {
  int step = 0;       ///< step index since the start of recording
  double time = 0.0;  ///< simulation time [s]
  std::string ego_id;
  Pose2 ego;                  ///< ego box-centre pose
  double ego_z = 0.0;         ///< ground height under the ego [m]
  std::vector<Agent> agents;  ///< all agents, the ego included (is_ego = true), sorted by id

  /// The ego agent; throws core::Error if absent.
  const Agent& egoAgent() const;
};

}  // namespace ogm::core
