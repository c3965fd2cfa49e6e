#pragma once
// Dempster-Shafer evidence on the frame {O, E} (occupied, empty) per cell, and its
// combination across time (Dempster's rule with information ageing, as in the
// reference code of Itkina et al. 2019 / Toyungyernsub et al. 2021; PAPER.md).
#include <vector>

#include "core/grids.hpp"

namespace ogm::grid {

/// Masses of one cell; m(O,E) = 1 - occ - free is "unknown".
struct Mass {
  float occ = 0.f;
  float free = 0.f;
  float unknown() const { return 1.f - occ - free; }
};

/// Information ageing of a prior: m_O- = min(alpha m_O, 1 - m_E), m_E- = min(alpha m_E, 1 - m_O).
Mass age(Mass prior, float alpha);

/// Dempster's rule of combination of two mass functions on {O, E}:
/// K = m1_E m2_O + m1_O m2_E;
/// m_O = (m1_O m2_U + m1_U m2_O + m1_O m2_O) / (1 - K), m_E likewise.
/// Total conflict (K = 1) has no Dempster combination: the second argument (the new
/// measurement) is returned then. `conflict`, when given, receives K.
Mass combine(Mass a, Mass b, float* conflict = nullptr);

/// Fuse a whole grid: posterior = combine(age(prior, alpha), measurement), cell by cell.
/// Grids must share a spec (throws core::Error otherwise). `conflict` (optional) is
/// resized to the cell count and receives K per cell.
void fuseGrid(const core::EvidentialGrid& prior, const core::EvidentialGrid& measurement, float alpha,
              core::EvidentialGrid& posterior, std::vector<float>* conflict = nullptr);

/// Pignistic transform p(O) = 0.5 (1 - m(E)) + 0.5 m(O) (unknown cell -> 0.5).
inline float pignistic(Mass m) { return 0.5f * (1.f - m.free) + 0.5f * m.occ; }

}  // namespace ogm::grid
