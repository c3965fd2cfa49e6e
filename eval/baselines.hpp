#pragma once
// The two non-learned baselines every evaluation includes. Both see only the observed
// eOGMs (never future poses or tracks). Layouts: [frames, 2, H, W] (m(O) plane, m(E) plane).
#include <vector>

#include "core/config/eval.hpp"

namespace ogm::eval {

/// Persistence: the last observed eOGM repeated for every predicted step. Returns
/// [steps, 2, rows, cols]. Throws core::Error for non-positive sizes.
std::vector<float> persistenceBaseline(const float* observed, int observed_frames, int rows, int cols, int steps = 15);

/// Constant velocity: dense optical flow (Farnebaeck, "Two-frame motion estimation based
/// on polynomial expansion", 2003; cv::calcOpticalFlowFarneback) between the p(O) grids
/// of the last two observed frames, then the last observed eOGM warped forward one flow
/// step per predicted step (bilinear, so m(O) + m(E) <= 1 holds; cells arriving from
/// outside the grid are unknown). Needs observed_frames >= 2.
std::vector<float> constantVelocityBaseline(const float* observed, int observed_frames, int rows, int cols,
                                            int steps = 15, const core::OpticalFlowConfig& flow = {});

}  // namespace ogm::eval
