#include "sim/agent_classes.hpp"

namespace ogm::sim {
using core::AgentClass;
using core::FineClass;

namespace {
AgentKind bySize(double length, double width) {
  if (length < 1.0 && width < 1.0) return {AgentClass::kPedestrian, FineClass::kPedestrian};
  if (length <= 2.5 && width <= 1.0) return {AgentClass::kBicyclist, FineClass::kBicyclist};
  if (length <= 6.5) return {AgentClass::kCar, FineClass::kCar};
  if (length <= 14.0) return {AgentClass::kOtherVehicle, FineClass::kTruck};
  return {AgentClass::kOtherVehicle, FineClass::kBus};
}
}  // namespace

AgentKind classifyVehicle(std::string_view v, double length, double width) {
  // Ordinary passenger vehicles: cars, unless a file gives them a truck's size.
  if (v == "passenger" || v == "private" || v == "taxi" || v == "hov" || v == "evehicle" || v == "vip") {
    return length <= 7.5 ? AgentKind{AgentClass::kCar, FineClass::kCar} : bySize(length, width);
  }
  if (v == "truck" || v == "trailer") return {AgentClass::kOtherVehicle, FineClass::kTruck};
  if (v == "bus" || v == "coach") return {AgentClass::kOtherVehicle, FineClass::kBus};
  if (v == "motorcycle" || v == "moped") return {AgentClass::kOtherVehicle, FineClass::kMotorcycle};
  if (v == "bicycle" || v == "scooter") return {AgentClass::kBicyclist, FineClass::kBicyclist};
  if (v == "pedestrian") return {AgentClass::kPedestrian, FineClass::kPedestrian};
  if (v == "tram" || v == "rail_urban" || v == "rail" || v == "rail_electric" || v == "rail_fast" || v == "ship" ||
      v == "cable_car" || v == "subway" || v == "aircraft" || v == "wheelchair" || v == "drone" || v == "container") {
    if (v == "wheelchair") return {AgentClass::kPedestrian, FineClass::kPedestrian};
    return {AgentClass::kOtherVehicle, FineClass::kOtherVehicle};
  }
  // delivery, emergency, authority, army, ignoring, custom1, custom2, unknown: by size.
  return bySize(length, width);
}

}  // namespace ogm::sim
