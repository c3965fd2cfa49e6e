#pragma once
// An evaluation report from in-memory results: metrics.json, table.md (the paper's
// format), per_step.csv, PLplot curves, qualitative figures, animations and index.html.
// Takes plain arrays, so it depends on neither the dataset reader nor the models.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/config/eval.hpp"
#include "core/grid_spec.hpp"
#include "eval/metrics.hpp"
#include "eval/semantic_metrics.hpp"

namespace ogm::eval {

/// One scored predictor.
struct ModelResult {
  std::string name;    ///< unique, e.g. "ours", "persistence", "constant_velocity", a file stem
  std::string kind;    ///< "model" | "pred" | "baseline"
  std::string source;  ///< checkpoint or prediction file; empty for baselines
  MetricsSummary metrics;
  /// Per scored sample, in split order (metrics.json `per_sample`): for paired comparisons.
  std::vector<SampleScores> per_sample;
  double latency_ms = -1;  ///< mean prediction time per sample [ms]; < 0 when not measured
  /// Semantic forecast quality, for predictors that forecast SMGMs (ours, a semantic module).
  std::optional<SemanticSummary> semantic;
};

/// One qualitative case: the ground truth over all frames and each model's prediction.
struct QualitativeCase {
  int sample = 0;                        ///< index in the split
  int observed = 5;                      ///< observed frames at the start of `gt`
  std::vector<float> gt;                 ///< [observed + steps, 2, H, W]
  std::vector<std::vector<float>> pred;  ///< per ModelResult, same order: [steps, 2, H, W]
};

struct ReportInput {
  core::GridSpec spec;
  double frame_dt = 0.1;  ///< time between frames [s]
  std::string data_file, split;
  std::vector<ModelResult> models;
  std::vector<QualitativeCase> cases;
  nlohmann::json provenance;  ///< pipeline::provenance() of the caller
  nlohmann::json config;      ///< the resolved configuration, recorded as is
  core::ReportConfig report;
};

struct ReportOutput {
  std::vector<std::string> files;     ///< written, relative to the report folder
  std::vector<std::string> warnings;  ///< e.g. figures skipped without OSMesa
};

/// metrics.json as written (also useful to tests and callers).
nlohmann::json metricsJson(const ReportInput& in);
/// table.md's text.
std::string markdownTable(const ReportInput& in);

/// Write the report into `dir` (created, or replaced as a whole: it is built under a
/// temporary name and renamed). Figures and animations need OSMesa; without it they are
/// skipped with a warning and the rest is written. Throws core::Error for an unwritable
/// folder or inconsistent input (a case's arrays not matching spec and models).
ReportOutput writeReport(const ReportInput& in, const std::filesystem::path& dir);

/// `s` with <, >, & and " replaced by their HTML entities (text and attribute values).
std::string htmlEscape(const std::string& s);

}  // namespace ogm::eval
