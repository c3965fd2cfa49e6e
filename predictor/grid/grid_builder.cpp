#include "predictor/grid/grid_builder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "predictor/grid/dempster.hpp"
#include "predictor/grid/dynamic_mask.hpp"
#include "predictor/grid/grid_transform.hpp"
#include "predictor/grid/segmentation_noise.hpp"
#include "predictor/grid/semantic_grid.hpp"

namespace ogm::grid {
namespace {

constexpr int kK = core::kNumSmgmClasses;

void checkUnit(const char* name, double v) {
  if (!(v >= 0.0 && v <= 1.0))
    throw core::Error(std::string("grid builder : ") + name + " " + std::to_string(v) + " outside [0, 1]");
}

}  // namespace

void validate(const core::GridBuilderConfig& c) {
  c.grid.validate();
  checkUnit("mass_occupied", c.mass_occupied);
  checkUnit("mass_free", c.mass_free);
  checkUnit("mass_ego", c.mass_ego);
  checkUnit("alpha", c.alpha);
  if (!(c.height_limit > 0.0)) {
    throw core::Error("grid builder : height_limit " + std::to_string(c.height_limit) + " m is not positive");
  }
  if (c.azimuth_bins < 8 || c.azimuth_bins > 65535) {
    throw core::Error("grid builder : azimuth_bins " + std::to_string(c.azimuth_bins) + " outside [8, 65535]");
  }
  if (!(c.ego_length >= 0.0) || !(c.ego_width >= 0.0)) {
    throw core::Error("grid builder : ego footprint " + std::to_string(c.ego_length) + " x " +
                      std::to_string(c.ego_width) + " m is negative");
  }
  if (!std::isfinite(c.sensor_x) || !std::isfinite(c.sensor_y)) {
    throw core::Error("grid builder : sensor position is not finite");
  }
  for (double v : {c.dynamic.vehicle_speed, c.dynamic.other_speed, c.dynamic.length_margin, c.dynamic.width_margin,
                   c.dynamic.agents_margin}) {
    if (!(v >= 0.0)) throw core::Error("grid builder : dynamic mask thresholds and margins must be >= 0");
  }
  validateNoise(c.noise);
}

GridBuilder::GridBuilder(const core::GridBuilderConfig& cfg) : cfg_(cfg) {
  validate(cfg_);
  remover_ = makeGroundRemover(cfg_.ground);
  meas_ = core::EvidentialGrid(cfg_.grid);
  posterior_ = core::EvidentialGrid(cfg_.grid);
  smgm_ = core::SemanticGrid(cfg_.grid);
  setEgoFootprint(cfg_.ego_length, cfg_.ego_width);
}

GridBuilder::~GridBuilder() = default;
GridBuilder::GridBuilder(GridBuilder&&) noexcept = default;
GridBuilder& GridBuilder::operator=(GridBuilder&&) noexcept = default;

void GridBuilder::reset() {
  prev_pose_.reset();
  posterior_ = core::EvidentialGrid(cfg_.grid);
}

void GridBuilder::setEgoFootprint(double length, double width) {
  if (!(length >= 0.0) || !(width >= 0.0)) {
    throw core::Error("GridBuilder::setEgoFootprint(...) : " + std::to_string(length) + " x " + std::to_string(width) +
                      " m is negative");
  }
  cfg_.ego_length = length;
  cfg_.ego_width = width;
  const core::GridSpec& s = cfg_.grid;
  ego_cells_.clear();
  ego_cells_mask_.assign(s.cellCount(), 0);
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) {
      const Eigen::Vector2d p = s.cellCentre(r, c);
      if (std::abs(p.x()) <= 0.5 * length && std::abs(p.y()) <= 0.5 * width) {
        ego_cells_.push_back(s.index(r, c));
        ego_cells_mask_[s.index(r, c)] = 1;
      }
    }
}

const SweepStats& GridBuilder::addSweep(const core::LabeledCloud& cloud, const core::Pose2& ego_pose,
                                        std::uint64_t frame_index) {
  const core::GridSpec& s = cfg_.grid;
  const std::size_t n = cloud.size(), cells = s.cellCount();
  const int bins = cfg_.azimuth_bins;
  stats_ = {};
  stats_.points = n;
  const float sx = static_cast<float>(cfg_.sensor_x), sy = static_cast<float>(cfg_.sensor_y);

  // 1. Geometry and ground removal (pluggable).
  geo_.compute(cloud, sx, sy);
  stats_.non_finite = geo_.non_finite;
  remover_->classify(cloud, geo_, ground_);

  // 2. Per-point SMGM ids (labels stand in for a segmenter's output), optional noise.
  const auto& lut = smgmLookup();
  point_ids_.resize(n);
  const std::uint16_t* labels = cloud.label.data();
  for (std::size_t i = 0; i < n; ++i) point_ids_[i] = lut[labels[i]];
  applySegmentationNoise(cloud, cfg_.noise, frame_index, point_ids_);
  const std::uint8_t* ids = point_ids_.data();

  // 3. One pass over the points: occupied cells, per-bin first occupied range and last
  //    ground range, SMGM counts. Points inside the ego footprint do not occupy or end
  //    rays (the footprint gets mass_ego); points above the height limit are ignored.
  occ_.assign(cells, 0);
  free_.assign(cells, 0);
  counts_.assign(cells * kK, 0);
  bin_occ_.assign(static_cast<std::size_t>(bins), std::numeric_limits<float>::infinity());
  bin_end_.assign(static_cast<std::size_t>(bins), -1.f);
  const float bin_scale = static_cast<float>(bins) / kTwoPi;
  const float hl = static_cast<float>(cfg_.height_limit);
  const float inv = static_cast<float>(1.0 / s.resolution);
  const float hr = static_cast<float>(s.rows * 0.5), hc = static_cast<float>(s.cols * 0.5);
  const float rows_f = static_cast<float>(s.rows), cols_f = static_cast<float>(s.cols);
  const float ego_hl = static_cast<float>(0.5 * cfg_.ego_length), ego_hw = static_cast<float>(0.5 * cfg_.ego_width);
  const float* xs = cloud.x.data();
  const float* ys = cloud.y.data();
  const float* zs = cloud.z.data();
  std::size_t ground_count = 0, above = 0, outside = 0;
  ground_pts_.clear();
  const std::uint8_t* valid = geo_.valid.data();
  const std::uint8_t* gnd = ground_.data();
  const float* az = geo_.azimuth.data();
  const float* rg = geo_.range.data();
  std::uint32_t* counts = counts_.data();
  std::uint8_t* occ = occ_.data();
  float* bin_occ = bin_occ_.data();
  float* bin_end = bin_end_.data();
  const std::size_t last_bin = bin_occ_.size() - 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    ground_count += gnd[i];
    if (zs[i] > hl) {
      ++above;
      continue;
    }
    // Truncation is floor here: the range check comes first (no std::floor call).
    const float fr = hr - ys[i] * inv, fc = hc + xs[i] * inv;
    const bool inside = fr >= 0.f && fr < rows_f && fc >= 0.f && fc < cols_f;
    std::int32_t cell = -1;
    if (inside) {
      cell = static_cast<std::int32_t>(fr) * s.cols + static_cast<std::int32_t>(fc);
      ++counts[static_cast<std::size_t>(cell) * kK + ids[i]];
    } else {
      ++outside;
    }
    if (std::fabs(xs[i]) <= ego_hl && std::fabs(ys[i]) <= ego_hw) continue;  // the ego's own body
    const std::size_t b = std::min(static_cast<std::size_t>(az[i] * bin_scale), last_bin);
    const float r = rg[i];
    if (gnd[i]) {
      bin_end[b] = r > bin_end[b] ? r : bin_end[b];
      if (cell >= 0) ground_pts_.push_back({static_cast<std::uint32_t>(cell), static_cast<std::uint32_t>(b), r});
    } else {
      bin_occ[b] = r < bin_occ[b] ? r : bin_occ[b];
      if (cell >= 0) occ[cell] = 1;
    }
  }
  stats_.ground = ground_count;
  stats_.above_limit = above;
  stats_.outside_grid = outside;

  // 4. Free space: one 2-D ray per azimuth bin, then ground returns' own cells (up to
  //    and including their cell, when before the first occupied range of their bin).
  castRays();
  for (const GroundPoint& g : ground_pts_) {
    if (!occ[g.cell] && g.range < bin_occ[g.bin]) free_[g.cell] = 1;
  }

  // 5. Measurement masses: one measurement per cell.
  const float mo = static_cast<float>(cfg_.mass_occupied), mf = static_cast<float>(cfg_.mass_free);
  meas_.spec = s;
  meas_.occ.assign(cells, 0.f);
  meas_.free.assign(cells, 0.f);
  for (std::size_t c = 0; c < cells; ++c) {
    if (occ_[c]) {
      meas_.occ[c] = mo;
      ++stats_.occupied_cells;
    } else if (free_[c]) {
      meas_.free[c] = mf;
      ++stats_.free_cells;
    }
  }
  for (std::size_t c : ego_cells_) {
    if (!occ_[c]) {
      ++stats_.occupied_cells;
      if (free_[c]) --stats_.free_cells;
    }
    meas_.occ[c] = static_cast<float>(cfg_.mass_ego);
    meas_.free[c] = 0.f;
  }

  // 6. SMGM: the priority rule per cell (semantic_grid.hpp); ego footprint optional.
  smgm_.spec = s;
  smgm_.ids.resize(cells);
  for (std::size_t c = 0; c < cells; ++c) smgm_.ids[c] = resolveCell(&counts_[c * kK]);
  if (cfg_.smgm_ego_footprint) {
    for (std::size_t c : ego_cells_) smgm_.ids[c] = static_cast<std::uint8_t>(core::SmgmClass::kEgo);
  }

  // 7. Temporal fusion: previous posterior shifted into this ego frame, aged, and
  //    combined with the measurement by Dempster's rule (ref code; PAPER.md).
  if (!cfg_.temporal_fusion || !prev_pose_) {
    posterior_ = meas_;
    if (cfg_.keep_conflict) conflict_.assign(cells, 0.f);
  } else {
    shiftGrid(posterior_, *prev_pose_, ego_pose, shifted_);
    fuseGrid(shifted_, meas_, static_cast<float>(cfg_.alpha), posterior_, cfg_.keep_conflict ? &conflict_ : nullptr);
  }
  if (!cfg_.keep_conflict) conflict_.clear();
  prev_pose_ = ego_pose;
  return stats_;
}

// Free space per azimuth bin: a 2-D ray from the sensor along the bin's centre, through
// the grid's cells in order (Amanatides & Woo, "A Fast Voxel Traversal Algorithm",
// 1987), free until the first occupied cell, or up to and including the cell of the
// bin's farthest ground return when no non-ground return ends it. Bins without any
// return give no evidence.
void GridBuilder::castRays() {
  const core::GridSpec& s = cfg_.grid;
  const int bins = cfg_.azimuth_bins;
  const double inv = 1.0 / s.resolution;
  const double u0 = s.cols * 0.5 + cfg_.sensor_x * inv, v0 = s.rows * 0.5 - cfg_.sensor_y * inv;
  const int col0 = static_cast<int>(std::floor(u0)), row0 = static_cast<int>(std::floor(v0));
  if (!s.contains(row0, col0)) return;  // sensor outside the grid: no rays through it
  const double dtheta = 2.0 * core::kPi / bins;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int b = 0; b < bins; ++b) {
    double limit;  // [m]
    if (std::isfinite(bin_occ_[static_cast<std::size_t>(b)])) {
      limit = bin_occ_[static_cast<std::size_t>(b)];
    } else if (bin_end_[static_cast<std::size_t>(b)] >= 0.f) {
      limit = bin_end_[static_cast<std::size_t>(b)];
    } else {
      continue;
    }
    const double th = (b + 0.5) * dtheta;
    const double du = std::cos(th) * inv, dv = -std::sin(th) * inv;  // cells per metre
    int col = col0, row = row0;
    const int sc = du > 0 ? 1 : -1, sr = dv > 0 ? 1 : -1;
    double tc = du != 0 ? (du > 0 ? col + 1 - u0 : u0 - col) / std::abs(du) : kInf;
    double tr = dv != 0 ? (dv > 0 ? row + 1 - v0 : v0 - row) / std::abs(dv) : kInf;
    const double dc = du != 0 ? 1.0 / std::abs(du) : kInf, dr = dv != 0 ? 1.0 / std::abs(dv) : kInf;
    while (true) {
      const std::size_t idx = s.index(row, col);
      if (occ_[idx]) break;
      free_[idx] = 1;
      if (tc < tr) {
        if (tc >= limit) break;
        col += sc;
        tc += dc;
      } else {
        if (tr >= limit) break;
        row += sr;
        tr += dr;
      }
      if (col < 0 || col >= s.cols || row < 0 || row >= s.rows) break;
    }
  }
}

core::Frame buildFrame(GridBuilder& builder, const core::LabeledCloud& cloud, const core::WorldState& ws) {
  const core::Agent& ego = ws.egoAgent();
  if (ego.length != builder.config().ego_length || ego.width != builder.config().ego_width) {
    builder.setEgoFootprint(ego.length, ego.width);
  }
  builder.addSweep(cloud, ws.ego, static_cast<std::uint64_t>(ws.step));
  core::Frame f;
  f.step = ws.step;
  f.time = ws.time;
  f.ego_pose = ws.ego;
  f.eogm = builder.eogm();
  f.smgm = builder.smgm();
  f.dynamic_mask = dynamicMask(builder.spec(), ws.ego, ws.agents, builder.config().dynamic);
  f.agents = agentRecords(builder.spec(), ws.ego, ws.agents, builder.config().dynamic);
  return f;
}

}  // namespace ogm::grid
