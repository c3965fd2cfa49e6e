#pragma once
// Regression suite settings (pipeline/regress.cpp): a list of cases, each a scenario,
// a seed, the frames to simulate, the 20-frame windows the predictor sees, a model
// checkpoint, optional planted faults, and the checks that must hold. Plain aggregates;
// YAML parsing in io/suite_yaml.cpp; schema and semantics in docs/REGRESSION.md.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ogm::core {

enum class CheckType : std::uint8_t {
  kMetric,             ///< predictor metric (mse, is, dynamic_mse): absolute or relative to persistence
  kObjectPersistence,  ///< held rate of moving objects of a class at a horizon
  kAgentCount,         ///< mean agents of a class per frame in the grid's surroundings
  kPoints,             ///< share of LiDAR points labelled with an SMGM class (after the label stage)
  kCells,              ///< mean share of grid cells of an SMGM class or an eOGM state
  kGroundRemoval,      ///< ground-point precision / recall against the simulator's labels, or ground height
  kAgentOccupancy,     ///< share of observed cells inside agents' boxes that the eOGM calls occupied
  kGoldenGrid,         ///< eOGM of a fixed synthetic sweep sequence vs. a committed float grid
  kGoldenRender,       ///< render of a committed input grid vs. a committed PNG
  kDeterminism,        ///< the case's simulation run twice (two processes) gives identical grids
};

/// One check of a case. Bounds: `min` / `max` are absolute; `min_ratio` / `max_ratio`
/// are relative to a non-learned reference's value of the same quantity on the same
/// data (predictor checks only; `ratio_to`, persistence by default), e.g. max_ratio 0.8 =
/// "at most 0.8 x persistence".
struct CheckConfig {
  CheckType type = CheckType::kMetric;
  std::string name;  ///< unique within the case ("" = derived from type and parameters)
  int line = 0;      ///< line in the suite file (messages)

  // kMetric / kObjectPersistence
  std::string metric;    ///< kMetric: "mse" | "is" | "dynamic_mse"
  int step = 0;          ///< kMetric: 0 = mean over the predicted steps, else 1..15
  double horizon = 1.0;  ///< kObjectPersistence: prediction horizon [s] (0.1 .. 1.5)
  int min_seen = 1;      ///< kObjectPersistence: fewer seen objects fail the check [-]
  std::string model;     ///< "" = the case's model (its report name "model")
  /// The reference of min_ratio / max_ratio: "persistence", "constant_velocity",
  /// "ego_motion_persistence" (eval::baselineNames(); the oracle is not a reference)
  std::string ratio_to = "persistence";

  // kAgentCount / kPoints / kCells / kAgentOccupancy: a class (agent class for
  // agent_count / agent_occupancy, SMGM class or eOGM state for points / cells, "all").
  std::string cls;

  // kGroundRemoval
  std::string quantity;  ///< "precision" | "recall" | "height" (mean z of classified ground points [m])

  // Bounds
  std::optional<double> min, max, min_ratio, max_ratio;

  // kGoldenGrid / kGoldenRender
  std::filesystem::path file;    ///< golden file (.npy float grid or .png), resolved against the suite file
  std::filesystem::path input;   ///< kGoldenRender: committed input grid (.npy [F, 2, H, W])
  std::string scene = "street";  ///< kGoldenGrid: built-in synthetic sweep sequence ("street")
  int frame = -1;                ///< kGoldenRender: frame of the input (-1 = last)
  int cell_px = 2;               ///< kGoldenRender: pixels per cell
  double tolerance = 1e-5;       ///< kGoldenGrid: largest |difference| of a mass [-]
  double max_bad_fraction = 0;   ///< kGoldenGrid: share of values allowed beyond tolerance [-]
};

/// A planted fault (docs/REGRESSION.md "Faults"): "NAME" or "NAME=VALUE".
struct FaultConfig {
  std::string name;    ///< semantic_zeroed | grid_mirrored | mount_height | pedestrians_as_others |
                       ///< untrained_model | temporal_fusion_off
  double value = 0.0;  ///< mount_height: offset [m] (default 0.5)
};

struct CaseConfig {
  std::string name;                   ///< unique in the suite; [A-Za-z0-9_-]
  int line = 0;                       ///< line in the suite file
  std::filesystem::path scenario;     ///< scenario YAML / .sumocfg, resolved against the suite file
  std::optional<std::uint64_t> seed;  ///< "" = the scenario's seed
  int frames = 60;                    ///< frames simulated (10 Hz) for the pipeline checks
  int sequences = 0;                  ///< 20-frame windows cut from the run for the predictor (0 = none)
  int stride = 20;                    ///< frames between window starts
  std::string model;                  ///< key of SuiteConfig::models, or a checkpoint path ("" = none)
  std::vector<FaultConfig> faults;    ///< planted faults (for the power test; normally empty)
  int timeout_s = 600;                ///< the case process is killed after this [s]
  std::vector<CheckConfig> checks;
  /// Set by the parser when this case is malformed (bad bound, unknown key, ...): the
  /// case fails with this message and the other cases still run.
  std::string error;
};

struct SuiteConfig {
  std::filesystem::path file;  ///< the suite file (absolute)
  std::string name;
  std::string description;
  /// Named checkpoints: name -> path (resolved against the suite file; "${VAR:-default}"
  /// expanded from the environment when loading).
  std::map<std::string, std::filesystem::path> models;
  std::vector<CaseConfig> cases;
};

}  // namespace ogm::core
