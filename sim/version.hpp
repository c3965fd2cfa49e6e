#pragma once
#include <string>
namespace ogm::sim {
/// The linked SUMO's version string, e.g. "SUMO 1.15.0" (no simulation needed).
std::string sumoVersion();
}  // namespace ogm::sim
