#pragma once
// `ogmsim generate`: synthetic training data (DESIGN.md "Dataset layout").
//
//   plan      makePlan(): a pure function of the arguments (and the scenario files),
//             computed before any simulation: which scenario, which seed sequence,
//             which split, how many frames and which window starts for every run.
//   workers   one child process per run in flight (libsumo allows one simulation per
//             process), at most --jobs at a time; each simulates its run, cuts and
//             compresses the 20-frame windows and hands them to the parent through a
//             pipe. Workers never touch the dataset file.
//   writer    the parent: writes each finished run to OUT.partial/run-NNNNNN.h5 (temp
//             name + rename), then joins the runs in plan order into OUT (temp name +
//             rename). --resume reuses the finished runs of OUT.partial/.
//   shards    --shard I/N makes the runs r with r % N == I; mergeShards() interleaves
//             N shard files back into exactly the file one machine would have written.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config/scenario.hpp"
#include "core/frame.hpp"
#include "io/dataset.hpp"

namespace ogm::pipeline {

// ---------------------------------------------------------------------------------------
// The run plan

/// One scenario as the plan sees it.
struct PlanScenario {
  std::string name;        ///< scenario name (unique within a plan)
  int max_frames = 200;    ///< longest recorded run (the scenario's duration, or --run-frames)
  bool test_only = false;  ///< --test-scenarios: all its runs go to the test split
};

struct PlanInput {
  std::vector<PlanScenario> scenarios;
  int sequences = 100;     ///< windows asked for, all splits together
  std::uint64_t seed = 1;  ///< base seed of every run's seed sequence
  int stride = 10;         ///< frames between window starts within a run
  int sequence_length = core::kSequenceLength;
  std::array<double, 3> fractions = {0.70, 0.15, 0.15};  ///< train / val / test share of the windows
};

struct PlannedRun {
  int slot = 0;      ///< index in RunPlan::runs (plan order)
  int scenario = 0;  ///< index in PlanInput::scenarios
  io::Split split = io::Split::kTrain;
  int index_in_split = 0;          ///< 0-based run number within its split
  int frames = 0;                  ///< recorded frames: (windows - 1) * stride + sequence_length
  std::vector<int> window_starts;  ///< frame index of each window's first frame
};

struct RunPlan {
  PlanInput input;
  std::vector<PlannedRun> runs;  ///< train runs, then val, then test

  /// SUMO seed of attempt `attempt` (0, 1, ...) of run `slot`: a fixed sequence per slot
  /// (the replacement for a run whose ego leaves early), in [1, 2^31 - 1].
  std::uint64_t runSeed(int slot, int attempt) const;
  std::array<std::size_t, 3> windowsPerSplit() const;
  std::size_t windows() const;
  std::size_t frames() const;  ///< distinct recorded frames of all runs
  /// Slots of shard `index` of `count` (slot % count == index), in plan order.
  std::vector<int> shardSlots(int index, int count) const;
  nlohmann::json toJson() const;
  static RunPlan fromJson(const nlohmann::json& j);
};

/// The plan (see the file comment). Splits: 0.7 / 0.15 / 0.15 of the windows, by run (a
/// run's windows never straddle splits); every split gets at least one window when
/// `sequences` >= 3, so small requests use more, shorter runs; runs of a split are spread
/// round-robin over its scenarios, at least one per scenario while windows last, with
/// window counts differing by at most one. Test-only scenarios fill the test split and
/// never appear in train/val. Throws core::Error naming the bad value.
RunPlan makePlan(const PlanInput& in);

// ---------------------------------------------------------------------------------------
// Frame sources (the per-frame pipeline sim -> lidar -> grid, or a test double)

/// Wall time spent per stage [ms]. sim_ms and lidar_ms include the per-run setup, also
/// given on its own: sim_setup_ms (SUMO start, network, warm-up, ego choice) and
/// lidar_setup_ms (world mesh, Embree static BVH, grid builder).
struct StageTimes {
  double sim_ms = 0, lidar_ms = 0, grid_ms = 0, export_ms = 0, encode_ms = 0;
  double sim_setup_ms = 0, lidar_setup_ms = 0;
  StageTimes& operator+=(const StageTimes& o);
  nlohmann::json toJson() const;
};

struct RunRequest {
  const core::ScenarioConfig* scenario = nullptr;
  std::uint64_t seed = 1;            ///< overrides the scenario's seed
  int frames = 0;                    ///< frames to record
  int threads = 1;                   ///< CPU threads this worker may use (TBB is capped to this too)
  std::filesystem::path kitti_dir;   ///< non-empty: write SemanticKITTI sweeps here (folder exists)
  std::filesystem::path tracks_csv;  ///< non-empty: write the tracks CSV here
};

/// Result of one attempt.
enum class RunOutcome {
  kComplete,  ///< all frames delivered
  kEgoLost,   ///< the ego left (or no usable ego appeared) early: retry with the next seed
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// What the dataset's root attributes should say for runs of `scenario` (grid spec,
  /// sensor preset and config JSON, grid config JSON). All scenarios of one dataset must
  /// describe equal layouts.
  virtual io::DatasetAttributes describe(const core::ScenarioConfig& scenario) = 0;
  /// Simulate one run, calling `on_frame` for frames 0 .. frames-1 in order. Throws
  /// core::Error on failures that another seed would not fix.
  virtual RunOutcome run(const RunRequest& req, const std::function<void(core::Frame&&)>& on_frame,
                         StageTimes& times) = 0;
};
/// Called once in each worker process (so a simulator singleton lives there only).
using FrameSourceFactory = std::function<std::unique_ptr<FrameSource>()>;

/// The real pipeline: pipeline::ScenarioRunner -> lidar -> grid builder.
FrameSourceFactory simulatorFrameSource();

// ---------------------------------------------------------------------------------------
// generate / merge

struct GenerateProgress {
  std::size_t runs_done = 0, runs_total = 0;
  std::size_t windows_done = 0, windows_total = 0;
  std::size_t frames_done = 0, frames_total = 0;  ///< distinct recorded frames
  double elapsed_s = 0;
  double frames_per_s = 0;  ///< since start (frames of runs reused by --resume excluded)
  double eta_s = -1;        ///< < 0 while unknown
  std::string phase;        ///< "simulating", "joining", "done"
};

struct GenerateOptions {
  std::vector<std::filesystem::path> scenarios;  ///< scenario YAML / .sumocfg files
  std::filesystem::path out;                     ///< FILE.h5
  int sequences = 100;
  std::uint64_t seed = 1;
  int stride = 10;                          ///< [frames]
  int run_frames = 0;                       ///< > 0: cap on recorded frames per run
  std::vector<std::string> test_scenarios;  ///< scenario names (or file stems)
  int shard_index = 0, shard_count = 1;     ///< --shard I/N
  int jobs = 1;                             ///< worker processes
  bool resume = false;
  bool force = false;          ///< overwrite OUT / discard OUT.partial
  bool export_kitti = false;   ///< OUT_kitti/<run>/ per run
  bool export_tracks = false;  ///< OUT_tracks/<run>.csv per run
  int deflate = 4;             ///< 0..9
  int max_agents = 64;         ///< M
  int max_attempts = 10;       ///< seeds tried per run before giving up
  /// Also compute GenerateResult::content_hash (io::datasetContentHash of OUT: reads the
  /// whole file back once it is complete; `ogmsim generate --stats` asks for it).
  bool content_hash = false;
  /// Called from the writer (the calling process) at least once a second and after each run.
  std::function<void(const GenerateProgress&)> progress;
  /// Warnings (e.g. "run 3: ego left at frame 57 with seed ..., retrying with seed ...").
  std::function<void(const std::string&)> warn;
};

/// One run simulated by this invocation, for --stats.
struct RunRecord {
  int slot = 0;
  std::string scenario;
  int frames = 0;
  int attempts = 1;
  double start_s = 0, end_s = 0;  ///< worker started / run finished, since the simulate phase began
  StageTimes stages;
};

struct GenerateResult {
  std::filesystem::path out;
  RunPlan plan;
  std::vector<int> slots;          ///< runs this invocation was responsible for
  std::size_t runs_simulated = 0;  ///< runs simulated now (not reused by --resume)
  std::size_t runs_resumed = 0;
  std::size_t attempts_replaced = 0;     ///< runs retried with the next seed
  std::array<std::size_t, 3> windows{};  ///< per split, in this file
  std::size_t frames_simulated = 0;      ///< distinct recorded frames simulated now
  double wall_s = 0, simulate_wall_s = 0, join_s = 0;
  double hash_s = 0;               ///< computing content_hash (not in wall_s)
  int jobs = 1;                    ///< worker processes used
  StageTimes stages;               ///< summed over workers (CPU-ish time)
  double write_ms = 0;             ///< writer: part files
  std::string content_hash;        ///< io::datasetContentHash(out); "" unless GenerateOptions::content_hash
  std::vector<RunRecord> run_log;  ///< the runs simulated now, in the order they finished
  nlohmann::json toJson() const;
};

/// `ogmsim generate`. Throws core::Error (one clear line) on bad arguments, an existing
/// OUT without `force`, an OUT.partial from another run without `resume`/`force`, settings
/// that differ from the interrupted run, unwritable folders, a full disk, and worker
/// failures. On failure OUT is untouched and finished runs stay in OUT.partial/.
GenerateResult generate(const GenerateOptions& opts, const FrameSourceFactory& source = simulatorFrameSource());

/// OUT.partial: where generate keeps the finished runs (one HDF5 file each) and its
/// settings until OUT is complete; --resume continues from it.
std::filesystem::path partialDir(const std::filesystem::path& out);

/// Throws core::Error "... (disk full)" when the folder of `target` has less than `bytes`
/// free or the process's file-size limit (ulimit -f) is below it.
void requireFreeSpace(const std::filesystem::path& target, std::uintmax_t bytes);

}  // namespace ogm::pipeline
