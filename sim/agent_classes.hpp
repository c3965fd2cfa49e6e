#pragma once
// SUMO vehicle classes -> the harness's agent classes and meshes (docs/SCENARIOS.md has
// the table). Pure functions, no libsumo.
#include <string_view>

#include "core/labels.hpp"
#include "core/world_state.hpp"

namespace ogm::sim {

struct AgentKind {
  core::AgentClass cls = core::AgentClass::kCar;
  core::FineClass shape = core::FineClass::kCar;
};

/// Map a SUMO vehicle class (`passenger`, `truck`, `ignoring`, `custom1`, ...) and the
/// vehicle's size [m] to an agent class and mesh. Classes that say what the vehicle is
/// (bus, truck, bicycle, ...) map directly; generic ones (`ignoring`, `custom1/2`,
/// `emergency`, `delivery`, unknown names) map by size:
/// length < 1 m and width < 1 m: pedestrian; length <= 2.5 m and width <= 1 m: bicyclist;
/// length <= 6.5 m: car (Waymo counts vans as cars); length <= 14 m: truck; longer: bus.
AgentKind classifyVehicle(std::string_view vclass, double length, double width);

/// Persons (SUMO's transportables) are pedestrians.
inline AgentKind personKind() { return {core::AgentClass::kPedestrian, core::FineClass::kPedestrian}; }

}  // namespace ogm::sim
