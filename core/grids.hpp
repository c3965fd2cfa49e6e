#pragma once
// Grid values: evidential occupancy (Dempster-Shafer masses on {O, E}) and semantic
// labels, row-major with GridSpec's indexing.
#include <cstdint>
#include <vector>

#include "core/grid_spec.hpp"

namespace ogm::core {

/// eOGM: m(O) and m(E) per cell; m(O,E) = 1 - m(O) - m(E) is "unknown".
struct EvidentialGrid {
  GridSpec spec;
  std::vector<float> occ;   ///< m(O)
  std::vector<float> free;  ///< m(E)

  EvidentialGrid() = default;
  /// All-unknown grid (0, 0 everywhere).
  explicit EvidentialGrid(const GridSpec& s) : spec(s), occ(s.cellCount(), 0.f), free(s.cellCount(), 0.f) {}
  /// Pignistic probability p(O) = 0.5 (1 - m(E)) + 0.5 m(O) of one cell.
  float pOcc(std::size_t i) const { return 0.5f * (1.f - free[i]) + 0.5f * occ[i]; }
  /// p(O) of every cell.
  std::vector<float> pOccupied() const;
};

/// SMGM: one SMGM id (0..11) per cell, 0 where no point fell.
struct SemanticGrid {
  GridSpec spec;
  std::vector<std::uint8_t> ids;

  SemanticGrid() = default;
  explicit SemanticGrid(const GridSpec& s) : spec(s), ids(s.cellCount(), 0) {}
};

}  // namespace ogm::core
