#pragma once
// Evaluation settings (eval/): metric thresholds, object persistence, the
// constant-velocity baseline's optical flow, report figures. Plain aggregate.
#include <vector>

namespace ogm::core {

struct MetricsConfig {
  // Image similarity (PAPER.md, Birk & Carpin via the ref code): p(O) -> classes.
  float is_occupied = 0.85f;  ///< p(O) >= this is "occupied" [-]
  float is_free = 0.20f;      ///< p(O) < this is "free"; in between is "unknown" [-]

  // Object persistence (beyond the paper): a moving agent that the ground truth sees
  // (>= persistence_min_cells of its box with p(O) >= persistence_seen) is "held" when
  // the prediction's p(O) > persistence_threshold on >= persistence_fraction of them.
  float persistence_seen = 0.85f;            ///< ground-truth p(O) for a cell to count as seen [-]
  int persistence_min_cells = 3;             ///< seen cells for an agent to count [cells]
  float persistence_threshold = 0.65f;       ///< prediction p(O) for a cell to be held; must be > 0.5 [-]
  float persistence_fraction = 0.5f;         ///< share of seen cells that must be held [-]
  float persistence_box_margin = 0.4f;       ///< added to box length and width, as the dynamic mask does [m]
  float moving_speed_vehicle = 5.0f / 3.6f;  ///< car / other vehicle counts as moving above [m/s]
  float moving_speed_other = 3.0f / 3.6f;    ///< bicyclist / pedestrian counts as moving above [m/s]
  bool exclude_ego = true;                   ///< skip agents whose box contains the ego-frame origin (the ego itself)
};

/// Constant-velocity baseline: OpenCV Farnebaeck dense flow between the last two
/// observed p(O) grids (cv::calcOpticalFlowFarneback's parameters).
struct OpticalFlowConfig {
  double pyr_scale = 0.5;   ///< image scale between pyramid levels [-]
  int levels = 3;           ///< pyramid levels (fewer when the coarsest would be < 16 cells)
  int winsize = 9;          ///< averaging window [cells]
  int iterations = 3;       ///< per pyramid level
  int poly_n = 5;           ///< pixel neighbourhood for the polynomial expansion [cells]
  double poly_sigma = 1.1;  ///< Gaussian sigma of the polynomial expansion [cells]
};

struct ReportConfig {
  int qualitative_cases = 3;                            ///< samples shown as figures/animations
  std::vector<int> qualitative_steps = {1, 5, 10, 15};  ///< predicted steps shown (0.1, 0.5, 1.0, 1.5 s)
  int cell_pixels = 2;                                  ///< figure pixels per grid cell [px]
  double frame_rate = 5.0;                              ///< animation frames per second [Hz]
  /// Samples (indices into the split) shown in addition to the qualitative_cases picked
  /// automatically, e.g. a straight-driving and a turning case chosen from the ego poses.
  std::vector<std::size_t> qualitative_samples;
};

struct EvalConfig {
  MetricsConfig metrics;
  OpticalFlowConfig flow;
  ReportConfig report;
};

}  // namespace ogm::core
