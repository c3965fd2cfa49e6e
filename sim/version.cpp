#include "sim/version.hpp"

#include <libsumo/libsumo.h>

namespace ogm::sim {
std::string sumoVersion() {
  try {
    return libsumo::Simulation::getVersion().second;
  } catch (const std::exception&) {
    return "SUMO (unknown version)";
  }
}
}  // namespace ogm::sim
