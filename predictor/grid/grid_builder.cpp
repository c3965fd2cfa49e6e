#include "predictor/grid/grid_builder.hpp"

#include <emmintrin.h>  // SSE2: part of the x86-64 baseline

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "predictor/grid/dempster.hpp"
#include "predictor/grid/dynamic_mask.hpp"
#include "predictor/grid/grid_transform.hpp"
#include "predictor/grid/segmentation_noise.hpp"
#include "predictor/grid/semantic_grid.hpp"

namespace ogm::grid {
namespace {

constexpr int kK = core::kNumSmgmClasses;

// Per-point quantities of step 3 for one block of points, branch-free over arrays
// that never alias (__restrict) so GCC vectorises it (SSE2, AVX2 or AVX-512 clones:
// OGM_GRID_SIMD_CLONES).
// Every output is what the per-point loop of step 3 needs, already selected:
//   key    the SMGM count slot cell * kK + id; points that do not count (non-finite,
//          above the height limit) and points outside the grid use the spare cell's row
//          (`spare` * kK + id, never resolved, cleared after each sweep);
//   occ    the cell a non-ground return marks occupied (`spare` when it marks none:
//          ground, outside the grid, not counted, or inside the ego's body);
//   bin    the azimuth bin; to_occ / to_end the point's contribution to the bin's first
//          occupied range (min) and farthest ground range (max), +inf / -inf (the
//          neutral elements) when it gives none;
//   cell   the grid cell (`spare` outside); gsel 1 for a ray-ending ground return inside
//          the grid (its own cell is free up to the bin's first occupied range);
// plus the block's counts for SweepStats.
struct PointParams {
  float hl, inv, hr, hc, rows_f, cols_f, ego_hl, ego_hw, bin_scale;
  std::uint32_t cols, spare, last_bin;
};
struct BlockCounts {
  std::uint32_t ground = 0, above = 0, outside = 0;
};
OGM_GRID_SIMD_CLONES BlockCounts pointBlock(const PointParams& p, std::size_t m, const float* __restrict xs,
                                            const float* __restrict ys, const float* __restrict zs,
                                            const float* __restrict az, const float* __restrict rg,
                                            const std::uint8_t* __restrict valid, const std::uint8_t* __restrict gnd,
                                            const std::uint8_t* __restrict ids, std::uint32_t* __restrict key_out,
                                            std::uint32_t* __restrict occ_out, std::uint32_t* __restrict bin_out,
                                            std::uint32_t* __restrict cell_out, std::uint32_t* __restrict gsel_out,
                                            float* __restrict to_occ_out, float* __restrict to_end_out) {
  constexpr float kInfF = std::numeric_limits<float>::infinity();
  std::uint32_t n_ground = 0, n_above = 0, n_outside = 0;
  for (std::size_t j = 0; j < m; ++j) {
    const bool v = valid[j] != 0, g = gnd[j] != 0;
    const float x = xs[j], y = ys[j];
    const bool high = zs[j] > p.hl;
    const bool count = v & !high;
    const float fr = p.hr - y * p.inv, fc = p.hc + x * p.inv;
    const bool inside = (fr >= 0.f) & (fr < p.rows_f) & (fc >= 0.f) & (fc < p.cols_f);
    // Truncation is floor here: only in-grid (non-negative) values are converted.
    const std::uint32_t row = static_cast<std::uint32_t>(static_cast<int>(inside ? fr : 0.f));
    const std::uint32_t col = static_cast<std::uint32_t>(static_cast<int>(inside ? fc : 0.f));
    const std::uint32_t cell = inside ? row * p.cols + col : p.spare;
    const bool body = (std::fabs(x) <= p.ego_hl) & (std::fabs(y) <= p.ego_hw);
    const bool ray = count & !body;
    // az * bin_scale lies in [0, bins]: the conversion gives what the size_t one did.
    const std::uint32_t b = static_cast<std::uint32_t>(static_cast<int>(az[j] * p.bin_scale));
    const float r = rg[j];
    cell_out[j] = cell;
    key_out[j] = (count ? cell : p.spare) * kK + ids[j];
    occ_out[j] = ray & !g ? cell : p.spare;
    bin_out[j] = b < p.last_bin ? b : p.last_bin;
    to_occ_out[j] = ray & !g ? r : kInfF;
    to_end_out[j] = ray & g ? r : -kInfF;
    gsel_out[j] = ray & g & inside;
    n_ground += v & g;
    n_above += v & high;
    n_outside += count & !inside;
  }
  return {n_ground, n_above, n_outside};
}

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
    throw core::Error("grid builder : sensor position (" + std::to_string(c.sensor_x) + ", " +
                      std::to_string(c.sensor_y) + ") m is not finite");
  }
  for (const auto& [name, v] :
       {std::pair{"vehicle_speed", c.dynamic.vehicle_speed}, std::pair{"other_speed", c.dynamic.other_speed},
        std::pair{"length_margin", c.dynamic.length_margin}, std::pair{"width_margin", c.dynamic.width_margin},
        std::pair{"agents_margin", c.dynamic.agents_margin}}) {
    if (!(v >= 0.0))
      throw core::Error(std::string("grid builder : dynamic.") + name + " " + std::to_string(v) + " must be >= 0");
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
  const std::uint8_t* lut = smgmLookup().data();
  point_ids_.resize(n);
  {
    const std::uint16_t* labels = cloud.label.data();
    std::uint8_t* out = point_ids_.data();  // a local pointer: no reload of data() per point
    for (std::size_t i = 0; i < n; ++i) out[i] = lut[labels[i]];
  }
  applySegmentationNoise(cloud, cfg_.noise, frame_index, point_ids_);
  const std::uint8_t* ids = point_ids_.data();

  // 3. Per block of points: occupied cells, per-bin first occupied range and last
  //    ground range, SMGM counts. Points inside the ego footprint do not occupy or end
  //    rays (the footprint gets mass_ego); points above the height limit are ignored.
  //    A vectorised pass (pointBlock) turns each point of the block into its count
  //    slot, bin, the bin contributions and the cell it occupies, all selected
  //    already (a point outside the grid or without a contribution uses the spare cell
  //    `cells` of occ_ and counts_, or the neutral +inf / -inf); then two short
  //    loops over the block's L1 arrays: (a) the counts, the occupied cells and the
  //    ground returns' records, (b) the bins' running min / max. Each gives exactly
  //    what updating the arrays point by point gives.
  const std::size_t spare = cells;
  occ_.assign(cells + 1, 0);
  free_.assign(cells + 1, 0);
  if (counts_.size() != (cells + 2) * kK || counts_dirty_) {
    counts_.assign((cells + 2) * kK, 0);
    counts_hi_.assign((cells + 1) * kK, 0);
    counts_hi_cell_.assign(cells + 1, 0);
  }
  counts_dirty_ = true;  // until step 6 has cleared the rows it used
  bin_occ_.assign(static_cast<std::size_t>(bins) + 1, std::numeric_limits<float>::infinity());
  bin_end_.assign(static_cast<std::size_t>(bins) + 1, -1.f);
  if (ground_pts_.size() < n) ground_pts_.resize(n);
  const float bin_scale = static_cast<float>(bins) / kTwoPi;
  const float hl = static_cast<float>(cfg_.height_limit);
  const float inv = static_cast<float>(1.0 / s.resolution);
  const float hr = static_cast<float>(s.rows * 0.5), hc = static_cast<float>(s.cols * 0.5);
  const float rows_f = static_cast<float>(s.rows), cols_f = static_cast<float>(s.cols);
  const float ego_hl = static_cast<float>(0.5 * cfg_.ego_length), ego_hw = static_cast<float>(0.5 * cfg_.ego_width);
  const std::uint32_t cols_u = static_cast<std::uint32_t>(s.cols);
  const float* xs = cloud.x.data();
  const float* ys = cloud.y.data();
  const float* zs = cloud.z.data();
  std::size_t ground_count = 0, above = 0, outside = 0, ng = 0;
  const std::uint8_t* valid = geo_.valid.data();
  const std::uint8_t* gnd = ground_.data();
  const float* az = geo_.azimuth.data();
  const float* rg = geo_.range.data();
  std::uint8_t* counts = counts_.data();
  std::uint32_t* counts_hi = counts_hi_.data();
  std::uint8_t* counts_hi_cell = counts_hi_cell_.data();
  std::uint8_t* occ = occ_.data();
  GroundPoint* gp = ground_pts_.data();
  float* bin_occ = bin_occ_.data();
  float* bin_end = bin_end_.data();
  const std::uint32_t last_bin = static_cast<std::uint32_t>(bins - 1), no_bin = static_cast<std::uint32_t>(bins);
  const std::uint32_t no_key = static_cast<std::uint32_t>((cells + 1) * kK);  // never written
  std::uint32_t prev_key = no_key, run_count = 0;
  std::uint32_t prev_b = no_bin;  // the bin whose running min / max are in acc_occ / acc_end
  __m128 acc_occ = _mm_set1_ps(bin_occ[no_bin]), acc_end = _mm_set1_ps(bin_end[no_bin]);
  const PointParams pp{
      hl, inv, hr, hc, rows_f, cols_f, ego_hl, ego_hw, bin_scale, cols_u, static_cast<std::uint32_t>(spare), last_bin};
  constexpr std::size_t kBlock = 512;  // the block's per-point arrays (14 KB) stay in L1
  alignas(16) std::uint32_t blk_key[kBlock], blk_occ[kBlock], blk_bin[kBlock], blk_cell[kBlock], blk_gsel[kBlock];
  alignas(16) float blk_to_occ[kBlock], blk_to_end[kBlock];
  // The running min / max of bin prev_b, 4 lanes each: written back (reduced over the
  // lanes) when the bin changes. min / max of a set do not depend on the grouping.
  auto flushBin = [&] {
    __m128 o = _mm_min_ps(acc_occ, _mm_movehl_ps(acc_occ, acc_occ));
    o = _mm_min_ss(o, _mm_shuffle_ps(o, o, 1));
    __m128 e = _mm_max_ps(acc_end, _mm_movehl_ps(acc_end, acc_end));
    e = _mm_max_ss(e, _mm_shuffle_ps(e, e, 1));
    bin_occ[prev_b] = _mm_cvtss_f32(o);
    bin_end[prev_b] = _mm_cvtss_f32(e);
  };
  for (std::size_t i0 = 0; i0 < n; i0 += kBlock) {
    const std::size_t m = std::min(kBlock, n - i0);
    const BlockCounts bc = pointBlock(pp, m, xs + i0, ys + i0, zs + i0, az + i0, rg + i0, valid + i0, gnd + i0,
                                      ids + i0, blk_key, blk_occ, blk_bin, blk_cell, blk_gsel, blk_to_occ, blk_to_end);
    ground_count += bc.ground;
    above += bc.above;
    outside += bc.outside;
    // (a) SMGM counts. Consecutive points often share a slot (a column of beams on one
    //     wall cell): the running count stays in a register while the key repeats and
    //     the array is read only when it changes (otherwise from a slot past the end
    //     that is never written, a select rather than a branch, so the load waits on no
    //     store-to-load forward). The same counts as incrementing point by point.
    //     In the same loop: the occupied cell (`spare` for none) and the ground
    //     return's record (written always, kept when selected).
    const float* brg = rg + i0;
    for (std::size_t j = 0; j < m; ++j) {
      const std::uint32_t key = blk_key[j];
      const std::uint32_t same = 0u - static_cast<std::uint32_t>(key == prev_key);  // all ones or zero
      const std::uint32_t src = (no_key & same) | (key & ~same);
      run_count = ((run_count & same) | (counts[src] & ~same)) + 1;
      if (__builtin_expect(run_count == 256, 0)) {  // carry into the cell's 32-bit counts
        counts_hi[key] += 256;
        counts_hi_cell[key / kK] = 1;
        run_count = 0;
      }
      counts[key] = static_cast<std::uint8_t>(run_count);
      prev_key = key;
      occ[blk_occ[j]] = 1;
      gp[ng] = {blk_cell[j], blk_bin[j], brg[j]};
      ng += blk_gsel[j];
    }
    // (b) Per bin, first occupied range (min) and farthest ground range (max), 4 points
    //     at a time while they share the running bin (a sweep in column order changes
    //     bin every ~100 points); a group that changes bin goes point by point.
    std::size_t j = 0;
    for (; j + 4 <= m; j += 4) {
      const __m128i bv = _mm_load_si128(reinterpret_cast<const __m128i*>(blk_bin + j));
      const __m128i eq = _mm_cmpeq_epi32(bv, _mm_set1_epi32(static_cast<int>(prev_b)));
      if (__builtin_expect(_mm_movemask_ps(_mm_castsi128_ps(eq)) == 0xF, 1)) {
        acc_occ = _mm_min_ps(_mm_load_ps(blk_to_occ + j), acc_occ);
        acc_end = _mm_max_ps(_mm_load_ps(blk_to_end + j), acc_end);
        continue;
      }
      for (std::size_t q = j; q < j + 4; ++q) {
        const std::uint32_t b = blk_bin[q];
        if (b != prev_b) {
          flushBin();
          acc_occ = _mm_set1_ps(bin_occ[b]);
          acc_end = _mm_set1_ps(bin_end[b]);
          prev_b = b;
        }
        acc_occ = _mm_min_ps(_mm_set1_ps(blk_to_occ[q]), acc_occ);
        acc_end = _mm_max_ps(_mm_set1_ps(blk_to_end[q]), acc_end);
      }
    }
    for (; j < m; ++j) {
      const std::uint32_t b = blk_bin[j];
      if (b != prev_b) {
        flushBin();
        acc_occ = _mm_set1_ps(bin_occ[b]);
        acc_end = _mm_set1_ps(bin_end[b]);
        prev_b = b;
      }
      acc_occ = _mm_min_ps(_mm_set1_ps(blk_to_occ[j]), acc_occ);
      acc_end = _mm_max_ps(_mm_set1_ps(blk_to_end[j]), acc_end);
    }
  }
  flushBin();  // the last bin's running values (or the spare slot)
  occ[spare] = 0;
  stats_.ground = ground_count;
  stats_.above_limit = above;
  stats_.outside_grid = outside;

  // 4. Free space: one 2-D ray per azimuth bin, then ground returns' own cells (up to
  //    and including their cell, when before the first occupied range of their bin).
  castRays();
  std::uint8_t* fr_cells = free_.data();
  for (std::size_t k = 0; k < ng; ++k) {
    const GroundPoint& q = gp[k];
    fr_cells[(!occ[q.cell]) & (q.range < bin_occ[q.bin]) ? q.cell : spare] = 1;  // no branch
  }

  // 5. Measurement masses: one measurement per cell.
  const float mo = static_cast<float>(cfg_.mass_occupied), mf = static_cast<float>(cfg_.mass_free);
  meas_.spec = s;
  meas_.occ.resize(cells);
  meas_.free.resize(cells);
  {
    float* m_occ = meas_.occ.data();
    float* m_free = meas_.free.data();
    const std::uint8_t* fc = free_.data();
    std::size_t n_occ = 0, n_free = 0;
    for (std::size_t c = 0; c < cells; ++c) {
      const bool o = occ[c] != 0, f = !o && fc[c] != 0;
      m_occ[c] = o ? mo : 0.f;
      m_free[c] = f ? mf : 0.f;
      n_occ += o;
      n_free += f;
    }
    stats_.occupied_cells = n_occ;
    stats_.free_cells = n_free;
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
  //    Only cells holding a count are resolved (an untouched cell's counts are all
  //    zero: id 0) and their count rows cleared again, so counts_ starts the next
  //    sweep zeroed without a full clear. A cell holds a count when a low byte is
  //    non-zero or it carried (a count of exactly 256 leaves the low byte 0).
  smgm_.ids.resize(cells);
  static_assert(kK == 12, "the row test reads 8 + 4 bytes");
  for (std::size_t c = 0; c < cells; ++c) {
    std::uint8_t* low = counts + c * kK;
    std::uint64_t w8;
    std::uint32_t w4;
    std::memcpy(&w8, low, 8);
    std::memcpy(&w4, low + 8, 4);
    if (!(w8 | w4 | counts_hi_cell[c])) {
      smgm_.ids[c] = 0;
      continue;
    }
    std::uint32_t row[kK];
    for (int k = 0; k < kK; ++k) row[k] = low[k];
    if (counts_hi_cell[c]) {
      std::uint32_t* high = counts_hi + c * kK;
      for (int k = 0; k < kK; ++k) row[k] += high[k];
      std::fill(high, high + kK, 0u);
      counts_hi_cell[c] = 0;
    }
    smgm_.ids[c] = resolveCell(row);
    std::fill(low, low + kK, std::uint8_t{0});
  }
  // The outside points' row.
  std::fill(counts + spare * kK, counts + (spare + 1) * kK, std::uint8_t{0});
  std::fill(counts_hi + spare * kK, counts_hi + (spare + 1) * kK, 0u);
  counts_hi_cell[spare] = 0;
  counts_dirty_ = false;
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
// The cells a bin's ray visits depend on the configuration only (the grid is fixed and
// ego-centred), so the traversal is computed once: per bin, the cells in order and, per
// cell, the distance t [m] at which the ray leaves it (the crossing the traversal
// compares with the limit before stepping on). A sweep then walks the table: stop at
// an occupied cell, else mark it free and stop once t >= limit. t is kept as the
// largest float not above the double crossing, so for a float limit L the test
// t >= L is exactly the double test (L <= t_double iff L <= round_down(t_double)).
void GridBuilder::castRays() {
  const core::GridSpec& s = cfg_.grid;
  const int bins = cfg_.azimuth_bins;
  const double inv = 1.0 / s.resolution;
  const double u0 = s.cols * 0.5 + cfg_.sensor_x * inv, v0 = s.rows * 0.5 - cfg_.sensor_y * inv;
  const int col0 = static_cast<int>(std::floor(u0)), row0 = static_cast<int>(std::floor(v0));
  if (!s.contains(row0, col0)) return;  // sensor outside the grid: no rays through it
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (ray_start_.size() != static_cast<std::size_t>(bins) + 1) {
    ray_cells_.clear();
    ray_t_.clear();
    ray_start_.assign(1, 0);
    const double dtheta = 2.0 * core::kPi / bins;
    for (int b = 0; b < bins; ++b) {
      const double th = (b + 0.5) * dtheta;
      const double du = std::cos(th) * inv, dv = -std::sin(th) * inv;  // cells per metre
      const int sc = du > 0 ? 1 : -1, sr = dv > 0 ? 1 : -1;
      double tc = du != 0 ? (du > 0 ? col0 + 1 - u0 : u0 - col0) / std::abs(du) : kInf;
      double tr = dv != 0 ? (dv > 0 ? row0 + 1 - v0 : v0 - row0) / std::abs(dv) : kInf;
      const double dc = du != 0 ? 1.0 / std::abs(du) : kInf;
      const double dr = dv != 0 ? 1.0 / std::abs(dv) : kInf;
      int col = col0, row = row0;
      while (true) {
        ray_cells_.push_back(static_cast<std::uint32_t>(s.index(row, col)));
        double t;
        if (tc < tr) {
          t = tc;
          col += sc;
          tc += dc;
        } else {
          t = tr;
          row += sr;
          tr += dr;
        }
        float tf = static_cast<float>(t);
        if (static_cast<double>(tf) > t) tf = std::nextafter(tf, -std::numeric_limits<float>::infinity());
        ray_t_.push_back(tf);
        if (col < 0 || col >= s.cols || row < 0 || row >= s.rows) break;
      }
      ray_start_.push_back(static_cast<std::uint32_t>(ray_cells_.size()));
    }
  }
  const std::uint8_t* occ = occ_.data();
  std::uint8_t* fr = free_.data();
  const std::uint32_t* cells = ray_cells_.data();
  const float* ts = ray_t_.data();
  for (int b = 0; b < bins; ++b) {
    float limit;  // [m]
    if (std::isfinite(bin_occ_[static_cast<std::size_t>(b)])) {
      limit = bin_occ_[static_cast<std::size_t>(b)];
    } else if (bin_end_[static_cast<std::size_t>(b)] >= 0.f) {
      limit = bin_end_[static_cast<std::size_t>(b)];
    } else {
      continue;
    }
    const std::uint32_t end = ray_start_[static_cast<std::size_t>(b) + 1];
    for (std::uint32_t k = ray_start_[static_cast<std::size_t>(b)]; k < end; ++k) {
      const std::uint32_t c = cells[k];
      if (occ[c]) break;
      fr[c] = 1;
      if (ts[k] >= limit) break;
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
