#pragma once
// One scenario run: load a scenario (YAML or .sumocfg), start the simulation, warm up,
// pick the ego, then advance one 10 Hz frame at a time. runSimulate() is
// `ogmsim simulate`: a per-frame loop of stages writing DIR atomically.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/config/scenario.hpp"
#include "core/road_geometry.hpp"
#include "core/world_state.hpp"

namespace ogm::sim {
class Simulation;
}

namespace ogm::pipeline {

struct RunnerOptions {
  int frames = -1;                    ///< frames to record (<= 0: the scenario's duration)
  std::string ego;                    ///< "" = the scenario's choice; "auto" or a SUMO vehicle id
  std::optional<std::uint64_t> seed;  ///< overrides the scenario's seed
};

/// Owns the simulation of one run. Construction does everything up to frame 0: load,
/// start SUMO, warm up, choose the ego. Throws core::Error on bad input.
class ScenarioRunner {
 public:
  ScenarioRunner(const std::filesystem::path& scenario, const RunnerOptions& opts);
  ScenarioRunner(core::ScenarioConfig cfg, const RunnerOptions& opts);
  ~ScenarioRunner();
  ScenarioRunner(const ScenarioRunner&) = delete;
  ScenarioRunner& operator=(const ScenarioRunner&) = delete;

  /// Advance one frame (0.1 s) and return the world at the new time, `step` = frame index
  /// (0 for the first call). Throws core::Error if the ego left the simulation, or if all
  /// requested frames have been produced.
  const core::WorldState& next();
  /// The last state returned by next().
  const core::WorldState& state() const { return state_; }
  bool done() const { return frame_ >= frames_; }

  const core::RoadGeometry& roadGeometry();
  /// The resolved configuration (seed, frames and ego as used).
  const core::ScenarioConfig& config() const { return cfg_; }
  std::uint64_t seed() const { return cfg_.seed; }
  int frames() const { return frames_; }
  int frame() const { return frame_; }
  const std::string& egoId() const { return ego_; }
  /// Simulation time of frame 0's predecessor (the moment the ego was chosen) [s].
  double startTime() const { return start_time_; }
  sim::Simulation& simulation() { return *sim_; }
  /// Wall time of the last next() [ms] (SUMO step + state pull).
  double lastStepMs() const { return last_step_ms_; }

 private:
  void start(const RunnerOptions& opts);

  core::ScenarioConfig cfg_;
  std::unique_ptr<sim::Simulation> sim_;
  core::WorldState state_;
  std::string ego_;
  int frames_ = 0;
  int frame_ = 0;
  double start_time_ = 0.0;
  double last_step_ms_ = 0.0;
};

struct SimulateOptions {
  std::filesystem::path scenario;  ///< scenario YAML or .sumocfg
  std::filesystem::path out;       ///< DIR, written atomically (replaced if it exists)
  int frames = -1;                 ///< <= 0: the scenario's duration
  std::string ego;                 ///< "" (scenario's), "auto" or an id
  std::optional<std::uint64_t> seed;
  bool export_kitti = false;  ///< SemanticKITTI sweeps (LiDAR stage)
  bool render = false;        ///< renders (eval stage)
  /// Called after every frame with (frame index, frames), e.g. for a progress line.
  std::function<void(int, int)> progress;
};

struct SimulateResult {
  std::filesystem::path out;
  int frames = 0;
  std::string ego_id;
  nlohmann::json summary;  ///< what summary.json holds
};

/// `ogmsim simulate`: writes DIR/tracks.csv (header
/// `step,time,id,class,x,y,z,yaw,length,width,height,speed,is_ego`) and DIR/summary.json
/// (frames, ego_id, agents_per_class, timing_ms medians per stage, provenance, resolved
/// config). Nothing appears at DIR unless the run finishes. Throws core::Error on bad input.
SimulateResult runSimulate(const SimulateOptions& opts);

/// One tracks.csv row per agent (fixed-precision, locale-independent formatting).
std::string tracksCsvHeader();
std::string tracksCsvRows(const core::WorldState& ws, int step);

}  // namespace ogm::pipeline
