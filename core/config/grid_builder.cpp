#include "core/config/grid_builder.hpp"

#include <string>

#include "core/error.hpp"

namespace ogm::core {

std::string_view groundMethodName(GroundMethod m) {
  switch (m) {
    case GroundMethod::kRegionGrowing:
      return "region_growing";
    case GroundMethod::kFixedHeight:
      return "fixed_height";
    case GroundMethod::kLabels:
      return "labels";
  }
  return "unknown";
}

GroundMethod groundMethodFromName(std::string_view name) {
  for (GroundMethod m : {GroundMethod::kRegionGrowing, GroundMethod::kFixedHeight, GroundMethod::kLabels})
    if (name == groundMethodName(m)) return m;
  throw Error("ground removal method '" + std::string(name) +
              "' unknown (allowed: region_growing, fixed_height, labels)");
}

}  // namespace ogm::core
