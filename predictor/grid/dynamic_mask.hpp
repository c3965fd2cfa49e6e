#pragma once
// Dynamic mask from ground-truth tracks (the Double-Prong reference code): an agent
// is dynamic above 5 km/h (car, other vehicle) or 3 km/h (bicyclist, pedestrian); its
// box, length and width each enlarged by 0.4 m, is rasterised into the ego grid. The
// same tracks in the ego frame are the dataset's `agents` records.
#include <cstdint>
#include <vector>

#include "core/config/grid_builder.hpp"
#include "core/frame.hpp"
#include "core/grid_spec.hpp"
#include "core/labeled_cloud.hpp"
#include "core/world_state.hpp"

namespace ogm::grid {

/// Whether an agent counts as moving under `cfg` (strictly faster than its threshold).
bool isDynamic(core::AgentClass cls, double speed, const core::DynamicMaskConfig& cfg);

/// Set to 1 every cell whose centre lies in the box (ego frame centre x, y, heading yaw,
/// full length and width) [m, rad].
void rasterizeBox(const core::GridSpec& spec, double x, double y, double yaw, double length, double width,
                  std::vector<std::uint8_t>& mask);

/// Mask of the moving agents (ego excluded) seen from the ego at `ego_pose` (world).
std::vector<std::uint8_t> dynamicMask(const core::GridSpec& spec, const core::Pose2& ego_pose,
                                      const std::vector<core::Agent>& agents, const core::DynamicMaskConfig& cfg);

/// Agents (ego excluded) in the ego frame, those whose centre lies within the grid's
/// extent + cfg.agents_margin, sorted by instance id.
std::vector<core::AgentRecord> agentRecords(const core::GridSpec& spec, const core::Pose2& ego_pose,
                                            const std::vector<core::Agent>& agents, const core::DynamicMaskConfig& cfg);

/// Mask from per-point moving flags (SemanticKITTI's moving-* labels): cells holding a
/// moving point, dilated by cfg.point_dilation cells (the box enlargement's stand-in).
std::vector<std::uint8_t> dynamicMaskFromPoints(const core::GridSpec& spec, const core::LabeledCloud& cloud,
                                                const std::vector<std::uint8_t>& moving,
                                                const core::DynamicMaskConfig& cfg);

}  // namespace ogm::grid
