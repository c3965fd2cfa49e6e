#pragma once
// `ogmsim regress`: scenario regression suites (docs/REGRESSION.md).
//
//   parent   runRegress(): loads the suite, runs every selected case in its own process
//            (the ogmsim binary re-executed as `ogmsim regress SUITE --case NAME --worker
//            --out DIR/cases/NAME`), at most `jobs` at a time, each killed after its
//            timeout; a crash, a SUMO abort or a timeout fails that case only. Then it
//            writes DIR/junit.xml (one testcase per check), DIR/summary.json,
//            DIR/summary.md and DIR/index.html.
//   worker   runCase(): one case in this process: simulate (SUMO -> LiDAR -> grid
//            builder, with the planted faults applied between stages), pipeline checks,
//            a determinism re-run in a second process, predictor checks through
//            `predict` + `evaluate` on the case's own 20-frame windows, golden grids and
//            renders. Writes DIR/result.json (and the evaluate report in DIR/report/).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/config/suite.hpp"
#include "core/frame.hpp"

namespace ogm::pipeline {

/// Result of one check.
struct CheckResult {
  std::string name;
  std::string type;
  bool pass = false;
  bool error = false;    ///< could not be evaluated (missing file, no data, crash): counts as failed
  double value = 0;      ///< the measured quantity (NaN when not measured)
  std::string bound;     ///< the bound that failed (or all bounds when passing), e.g. "max_ratio 0.8 x persistence"
  double limit = 0;      ///< the failing (or tightest) limit in the value's units (NaN if none)
  double reference = 0;  ///< the persistence baseline's value for ratio bounds (NaN otherwise)
  std::string message;   ///< one line: which bound, the value, the limit
  double seconds = 0;    ///< time attributed to the check (its stage) [s]
  std::vector<std::string> artifacts;  ///< files beside the report (diff images), relative to the case folder
  nlohmann::json toJson() const;
  static CheckResult fromJson(const nlohmann::json& j);
};

struct CaseResult {
  std::string name;
  bool crashed = false;       ///< the case process failed (exit status / signal / timeout / no result)
  std::string crash_message;  ///< why, with the tail of its log
  std::vector<CheckResult> checks;
  double seconds = 0;
  std::uint64_t seed = 0;
  nlohmann::json provenance = nlohmann::json::object();
  nlohmann::json stats = nlohmann::json::object();  ///< everything measured (per class, per stage times)
  bool passed() const;
  nlohmann::json toJson() const;
  static CaseResult fromJson(const nlohmann::json& j);
};

struct RegressOptions {
  std::filesystem::path suite;
  std::filesystem::path out;                 ///< report folder
  std::filesystem::path junit;               ///< "" = out/junit.xml
  std::vector<std::string> cases;            ///< only these (empty = all)
  bool update_golden = false;                ///< rewrite golden files (printing what changes) instead of comparing
  int jobs = 1;                              ///< case processes at a time
  int threads = 1;                           ///< CPU threads per case process (LiDAR, Torch, metrics)
  std::optional<std::uint64_t> seed_offset;  ///< added to every case's seed (no-false-alarm runs)
  std::vector<core::FaultConfig> faults;     ///< planted in every selected case (power test)
  std::map<std::string, std::filesystem::path> models;  ///< overrides of the suite's `models:`
  std::filesystem::path binary;                         ///< the ogmsim binary to re-execute ("" = /proc/self/exe)
  /// Folder of cached healthy simulations ("" = none): runs whose faults act after the
  /// grid builder reuse them (docs/REGRESSION.md "Faults").
  std::filesystem::path sim_cache;
  /// Progress lines for the app (case started / finished, golden changes).
  std::function<void(const std::string&)> log;
};

struct RegressResult {
  std::vector<CaseResult> cases;
  int checks = 0, failures = 0;
  double seconds = 0;
  std::filesystem::path junit, summary, index;
  bool passed() const { return failures == 0; }
};

/// Problems that stop a case from running (missing scenario, model, golden or input file,
/// a malformed case), one line each, prefixed by the case name; empty = runnable.
/// `update_golden` tolerates missing golden files (they will be written).
std::vector<std::string> validateSuite(const core::SuiteConfig& suite, bool update_golden = false,
                                       const std::map<std::string, std::filesystem::path>& models = {});

/// The parent (see the file comment). Throws core::Error for a suite that cannot be loaded,
/// an unknown --case name, an unwritable output folder; failing cases are results.
RegressResult runRegress(const RegressOptions& o);

/// A few lines: cases and checks passed, then each failing check's message.
std::string summaryText(const RegressResult& r);

/// Options of the worker for one case (the parent passes them on the command line).
struct CaseRunOptions {
  std::filesystem::path out;  ///< case folder: result.json, log, report/, failures/
  bool update_golden = false;
  int threads = 1;
  std::optional<std::uint64_t> seed_offset;
  std::vector<core::FaultConfig> faults;  ///< added to the case's own
  std::map<std::string, std::filesystem::path> models;
  std::filesystem::path binary;     ///< for the determinism re-run
  std::filesystem::path sim_cache;  ///< see RegressOptions::sim_cache
  /// Internal: only simulate and write the grids' digest to `out`/digest.json.
  bool digest_only = false;
  std::function<void(const std::string&)> log;
};

/// The worker: run `case_name` of `suite` in this process; writes out/result.json and
/// returns it. Never throws for a case problem (it becomes a failed check); throws
/// core::Error only for an unknown case or an unwritable folder.
CaseResult runCase(const core::SuiteConfig& suite, const std::string& case_name, const CaseRunOptions& o);

// ---------------------------------------------------------------------------------------
// Pieces with their own tests.

/// JUnit XML of a suite run: one <testsuite> per case, one <testcase> per check (failure
/// message: bound, value, limit), a crashed case as one errored testcase; provenance and
/// case settings as <properties>.
std::string junitXml(const std::string& suite_name, const std::vector<CaseResult>& cases,
                     const nlohmann::json& provenance);

/// Float grids as NumPy .npy (little-endian float32, C order): golden grids and inputs.
struct NpyArray {
  std::vector<std::size_t> shape;
  std::vector<float> data;
};
void writeNpy(const std::filesystem::path& file, const NpyArray& a);
/// Throws core::Error naming the file for a missing file or an unsupported layout.
NpyArray readNpy(const std::filesystem::path& file);

/// Planted faults, applied between the stages of the case pipeline (docs/REGRESSION.md).
struct FaultSet {
  bool semantic_zeroed = false;        ///< SMGM ids set to 0 (unobserved) after the grid builder
  bool grid_mirrored = false;          ///< eOGM and SMGM mirrored left/right (rows flipped)
  double mount_height_offset = 0.0;    ///< every point's z shifted by this (mount calibration off) [m]
  bool pedestrians_as_others = false;  ///< pedestrian points relabelled 'undefined' (-> SMGM others)
  bool untrained_model = false;        ///< the checkpoint replaced by a freshly initialised model
  bool temporal_fusion_off = false;    ///< grid builder without Dempster fusion across time
  static FaultSet from(const std::vector<core::FaultConfig>& faults);
  bool any() const;
};

/// The eOGMs of the built-in synthetic sweep sequence `scene` ("street": 5 sweeps of
/// grid::syntheticStreet seen by a 32-beam, 1024-column sensor, the ego driving at 8 m/s) through a grid builder with
/// the default configuration and `faults`: [5, 2, H, W] (m(O), m(E)).
NpyArray syntheticGoldenGrids(const std::string& scene, const FaultSet& faults);

}  // namespace ogm::pipeline
