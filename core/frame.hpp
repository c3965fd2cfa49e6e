#pragma once
// One 10 Hz frame of grids, and a sequence of them (20 frames: 5 observed, 15 predicted).
#include <cstdint>
#include <string>
#include <vector>

#include "core/grids.hpp"
#include "core/pose.hpp"
#include "core/world_state.hpp"

namespace ogm::core {

/// An agent in the ego frame of one frame (the dataset's `agents` row).
struct AgentRecord {
  std::uint32_t id = 0;  ///< numeric instance id (stable within a run)
  AgentClass cls = AgentClass::kCar;
  float x = 0, y = 0, yaw = 0;  ///< ego frame [m, rad]
  float length = 0, width = 0;  ///< [m]
  float speed = 0;              ///< [m/s]
};

struct Frame {
  int step = 0;
  double time = 0.0;  ///< [s]
  Pose2 ego_pose;     ///< ego in the world
  EvidentialGrid eogm;
  SemanticGrid smgm;
  std::vector<std::uint8_t> dynamic_mask;  ///< 1 = cell of a moving object
  std::vector<AgentRecord> agents;
};

inline constexpr int kSequenceLength = 20;
inline constexpr int kObservedFrames = 5;
inline constexpr int kPredictedFrames = 15;

struct Sequence {
  std::string scenario;
  std::uint64_t run_seed = 0;
  int start_step = 0;
  std::vector<Frame> frames;
};

}  // namespace ogm::core
