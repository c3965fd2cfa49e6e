#include "core/world_state.hpp"

#include "core/error.hpp"

namespace ogm::core {

std::string_view agentClassName(AgentClass c) {
  switch (c) {
    case AgentClass::kCar:
      return "car";
    case AgentClass::kOtherVehicle:
      return "other_vehicle";
    case AgentClass::kBicyclist:
      return "bicyclist";
    case AgentClass::kPedestrian:
      return "pedestrian";
  }
  return "car";
}

const Agent& WorldState::egoAgent() const {
  for (const auto& a : agents) {
    if (a.is_ego) return a;
  }
  throw Error("WorldState::egoAgent() : no ego among " + std::to_string(agents.size()) + " agents at step " +
              std::to_string(step));
}

}  // namespace ogm::core
