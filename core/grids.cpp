#include "core/grids.hpp"

namespace ogm::core {

std::vector<float> EvidentialGrid::pOccupied() const {
  std::vector<float> p(occ.size());
  for (std::size_t i = 0; i < occ.size(); ++i) p[i] = pOcc(i);
  return p;
}

}  // namespace ogm::core
