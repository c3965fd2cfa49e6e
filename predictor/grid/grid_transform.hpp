#pragma once
// Moving an ego-centred grid into another ego frame (the previous posterior into the
// current frame before fusion, as the reference code does): nearest-neighbour
// resampling; cells whose source lies outside the previous grid become unknown.
#include "core/grids.hpp"
#include "core/pose.hpp"

namespace ogm::grid {

/// Resample `prev` (ego frame at `prev_pose`) into the ego frame at `cur_pose` (both
/// world poses). Each output cell takes the value of the input cell containing its
/// centre; cells sourced outside the grid are (0, 0). `out` must not alias `prev`.
void shiftGrid(const core::EvidentialGrid& prev, const core::Pose2& prev_pose, const core::Pose2& cur_pose,
               core::EvidentialGrid& out);

}  // namespace ogm::grid
