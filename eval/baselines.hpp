#pragma once
// The non-learned references every evaluation includes. Persistence and constant
// velocity see only the observed eOGMs; ego-motion persistence also the observed ego
// poses (odometry, which every vehicle has); oracle motion is an oracle, not a forecast:
// it reads the true future ego poses and agent boxes. Layouts: [frames, 2, H, W]
// (m(O) plane, m(E) plane).
#include <cstdint>
#include <vector>

#include "core/config/eval.hpp"
#include "core/grid_spec.hpp"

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

/// Ego-motion persistence: the last observed eOGM carried into the ego frame of each
/// future step, with the ego motion extrapolated from the observed poses only (the last
/// observed step's rigid motion repeated: constant speed and yaw rate). Bilinear;
/// cells whose source lies outside the last grid are unknown. `ego_pose` is
/// [observed_frames, 3] (world x, y, yaw); observed_frames >= 2.
std::vector<float> egoMotionPersistenceBaseline(const float* observed, const double* ego_pose, int observed_frames,
                                                const core::GridSpec& grid, int steps = 15);

/// The true future of one sample that oracle motion reads.
struct OracleInput {
  const double* ego_pose = nullptr;            ///< [observed + steps, 3] world x, y, yaw
  const float* agents = nullptr;               ///< [observed + steps, M, 8] (io::packAgent rows, ego frame)
  const std::uint8_t* agents_valid = nullptr;  ///< [observed + steps, M]
  int max_agents = 0;                          ///< M
};

/// Oracle motion (labelled an oracle wherever it is reported): the static world of the
/// last observed eOGM carried by the true future ego poses, and the cells of each agent's
/// box (grown by `box_margin` [m]) moved rigidly with its true future box (matched by
/// id). Cells an agent leaves, and cells from outside the last grid, are unknown: it
/// says how much of the error is motion, and how much is what no one could have seen.
std::vector<float> oracleMotionBaseline(const float* observed, int observed_frames, const OracleInput& truth,
                                        const core::GridSpec& grid, int steps = 15, float box_margin = 0.3f);

}  // namespace ogm::eval
