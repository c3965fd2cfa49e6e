#pragma once
// Semantic grid (SMGM) rules and the per-point SMGM ids the builder reads from labels.
#include <array>
#include <cstdint>
#include <vector>

#include "core/labeled_cloud.hpp"
#include "core/labels.hpp"

namespace ogm::grid {

/// Priority tier of an SMGM id in the cell rule: ego 4, movable agents (car, other
/// vehicle, bicyclist, pedestrian) 3, static structure (traffic object, building,
/// vegetation, others) 2, ground (road, undrivable surface) 1, unobserved 0.
int smgmTier(std::uint8_t id);

/// The label of a cell from the counts of its points per SMGM id: the highest tier
/// present wins, then the most points within that tier, then the lowest id; 0 when the
/// cell holds no point.
std::uint8_t resolveCell(const std::uint32_t* counts /* [core::kNumSmgmClasses] */);

/// Fine label id -> SMGM id for all 65536 raw ids (unknown ids -> others, 11).
const std::array<std::uint8_t, 65536>& smgmLookup();

/// Per-point SMGM ids of a cloud (no noise).
std::vector<std::uint8_t> pointSmgmIds(const core::LabeledCloud& cloud);

}  // namespace ogm::grid
