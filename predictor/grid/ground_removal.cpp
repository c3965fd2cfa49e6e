#include "predictor/grid/ground_removal.hpp"

#include <xmmintrin.h>  // SSE: part of the x86-64 baseline

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace ogm::grid {
namespace {

// Radial height-grid region growing (Postica et al. 2016, as used by the reference
// pipeline). Polar cells: `sectors` azimuth sectors x rings of `ring_width`.
class RegionGrowing final : public GroundRemover {
 public:
  explicit RegionGrowing(const core::GroundRemovalConfig& c) : cfg_(c) {
    if (c.sectors < 3 || c.sectors > 100000) {
      throw core::Error("RegionGrowing : sectors " + std::to_string(c.sectors) + " outside [3, 100000]");
    }
    if (!(c.ring_width > 0.0) || !(c.max_range > c.ring_width)) {
      throw core::Error("RegionGrowing : ring_width " + std::to_string(c.ring_width) + " m / max_range " +
                        std::to_string(c.max_range) + " m invalid (need 0 < ring_width < max_range)");
    }
    for (const auto& [name, v] :
         {std::pair{"max_step", c.max_step}, std::pair{"max_slope", c.max_slope}, std::pair{"max_gap", c.max_gap},
          std::pair{"point_tolerance", c.point_tolerance}, std::pair{"vertical_tolerance", c.vertical_tolerance},
          std::pair{"seed_radius", c.seed_radius}}) {
      if (!(v >= 0.0)) throw core::Error(std::string("RegionGrowing : ") + name + " " + std::to_string(v) + " < 0");
    }
    sectors_ = c.sectors;
    rings_ = static_cast<int>(std::ceil(c.max_range / c.ring_width));
    const std::size_t n = static_cast<std::size_t>(sectors_) * static_cast<std::size_t>(rings_);
    minz_.resize(n + 1);  // + a read-only slot for step 1
    maxz_.resize(n + 1);
    est_.resize(n);
    gap_.resize(n);
  }
  std::string_view name() const override { return "region_growing"; }

  void classify(const core::LabeledCloud& cloud, const SweepGeometry& geo, std::vector<std::uint8_t>& ground) override {
    const std::size_t n = cloud.size();
    ground.resize(n);  // every entry written in step 3
    cell_.resize(n);
    std::fill(minz_.begin(), minz_.end(), std::numeric_limits<float>::infinity());
    std::fill(maxz_.begin(), maxz_.end(), -std::numeric_limits<float>::infinity());
    const float sector_scale = static_cast<float>(sectors_) / kTwoPi;
    const float inv_rw = static_cast<float>(1.0 / cfg_.ring_width);
    const int last_s = sectors_ - 1, last_k = rings_ - 1;
    const float* zs = cloud.z.data();
    // 1. Lowest and highest return per polar cell (sector-major: a radial walk is
    //    contiguous). Points beyond max_range do not shape the grid and are judged
    //    against their sector's last ring. Each point gets an index into the threshold
    //    table of step 3: its cell c (< cells), cells + c for a far point, 2 cells for a
    //    non-finite one. The index pass is branch-free and vectorises; the min/max
    //    scatter after it touches only the near points.
    const std::uint32_t cells = static_cast<std::uint32_t>(est_.size());
    const float max_r = static_cast<float>(rings_) * static_cast<float>(cfg_.ring_width);
    polarIndex(geo.valid.data(), geo.azimuth.data(), geo.range.data(), cell_.data(), n, sector_scale, inv_rw, last_s,
               last_k, rings_, max_r, cells);
    const std::uint32_t* ci = cell_.data();
    float* minz = minz_.data();
    float* maxz = maxz_.data();
    // Consecutive points often share a cell (a wall seen by a column of beams): the
    // running min/max stays in registers while the cell repeats instead of being read
    // back from the value just stored (a store-to-load forward per point). The arrays
    // are written every point, so they always hold the same minima and maxima.
    std::uint32_t prev = cells;  // no cell
    // The running values live in vector registers (__m128, lane 0) and are loaded and
    // stored there directly: as plain floats GCC kept them in integer registers and
    // moved them to and from XMM around every minss / maxss, which lengthened the
    // chain through them. min_ss(z, m) / max_ss(z, m) are `z < m ? z : m` /
    // `z > m ? z : m` exactly.
    __m128 run_min = _mm_setzero_ps(), run_max = _mm_setzero_ps();
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t c = ci[i];
      if (c >= cells) continue;
      if (c != prev) {
        run_min = _mm_load_ss(minz + c);
        run_max = _mm_load_ss(maxz + c);
        prev = c;
      }
      const __m128 z = _mm_load_ss(zs + i);
      run_min = _mm_min_ss(z, run_min);
      run_max = _mm_max_ss(z, run_max);
      _mm_store_ss(minz + c, run_min);
      _mm_store_ss(maxz + c, run_max);
    }

    // 2. Grow ground outwards ring by ring. Inside the seed radius the reference is the
    //    ego's own ground (z = 0 in the ego frame); beyond, a cell is ground when its
    //    lowest return is within max_step + max_slope * distance of the ground estimate
    //    of its own sector's previous ring, or of an observed ground cell of a
    //    neighbouring sector's previous ring. The slope allowance covers the distance
    //    since the last observed ground (capped at max_gap), and only cells without
    //    vertical structure get it: a cell whose returns span more than max_step
    //    vertically by more than vertical_spread (a wall or a car's face seen without ground
    //    in front) must be within
    //    max_step of the reference. Rejected or empty cells carry their sector's
    //    estimate outwards.
    const float rw = static_cast<float>(cfg_.ring_width);
    const float step = static_cast<float>(cfg_.max_step), slope = static_cast<float>(cfg_.max_slope);
    const float max_gap = static_cast<float>(cfg_.max_gap);
    const float vspread = static_cast<float>(cfg_.vertical_spread);
    const int seed_rings = std::clamp(static_cast<int>(std::ceil(cfg_.seed_radius / cfg_.ring_width)), 1, rings_);
    for (int k = 0; k < rings_; ++k) {
      for (int s = 0; s < sectors_; ++s) {
        const std::size_t c = static_cast<std::size_t>(s) * rings_ + k;
        const float mz = minz_[c];
        if (k < seed_rings) {
          if (std::fabs(mz) <= step) {
            est_[c] = mz;
            gap_[c] = 0.f;
          } else {
            est_[c] = 0.f;
            gap_[c] = (k + 0.5f) * rw;
          }
          continue;
        }
        const std::size_t prev = c - 1;
        bool accept = false;
        if (std::isfinite(mz)) {
          const bool vertical = maxz_[c] - mz > vspread;
          auto ok = [&](std::size_t j) {
            const float allowance = vertical ? 0.f : slope * std::min(gap_[j] + rw, max_gap);
            return std::fabs(mz - est_[j]) <= step + allowance;
          };
          accept = ok(prev);
          if (!accept) {
            const int sl = s == 0 ? last_s : s - 1, sr = s == last_s ? 0 : s + 1;
            for (int sn : {sl, sr}) {
              const std::size_t j = static_cast<std::size_t>(sn) * rings_ + k - 1;
              if (gap_[j] == 0.f && ok(j)) {
                accept = true;
                break;
              }
            }
          }
        }
        if (accept) {
          est_[c] = mz;
          gap_[c] = 0.f;
        } else {
          est_[c] = est_[prev];
          gap_[c] = gap_[prev] + rw;
        }
      }
    }
    // 3. A point is ground when it lies within point_tolerance above its cell's ground.
    //    Cells with vertical structure (a wall's or a car's foot) use the tighter
    //    vertical_tolerance so the structure's lowest returns stay non-ground. The
    //    per-cell threshold est + tolerance is the same float sum the per-point test
    //    made; far points use tol (no vertical test), non-finite ones NaN (never ground).
    const float tol = static_cast<float>(cfg_.point_tolerance), vtol = static_cast<float>(cfg_.vertical_tolerance);
    thr_.resize(2 * static_cast<std::size_t>(cells) + 1);
    for (std::size_t c = 0; c < cells; ++c) {
      const bool vertical = maxz_[c] - minz_[c] > vspread;
      thr_[c] = est_[c] + (vertical ? vtol : tol);
      thr_[cells + c] = est_[c] + tol;
    }
    thr_[2 * static_cast<std::size_t>(cells)] = std::numeric_limits<float>::quiet_NaN();
    groundTest(zs, thr_.data(), ci, ground.data(), n);
  }

 private:
  core::GroundRemovalConfig cfg_;
  int sectors_ = 0, rings_ = 0;
  std::vector<float> minz_, maxz_, est_, gap_, thr_;
  std::vector<std::uint32_t> cell_;

  // Step 3's per-point test (a gather; vectorised with AVX2).
  OGM_GRID_SIMD_CLONES static void groundTest(const float* __restrict zs, const float* __restrict thr,
                                              const std::uint32_t* __restrict ci, std::uint8_t* __restrict gd,
                                              std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) gd[i] = zs[i] <= thr[ci[i]];
  }

  // Step 1's index per point (see classify()); __restrict parameters so GCC vectorises.
  OGM_GRID_SIMD_CLONES static void polarIndex(const std::uint8_t* __restrict valid, const float* __restrict az,
                                              const float* __restrict rg, std::uint32_t* __restrict out, std::size_t n,
                                              float sector_scale, float inv_rw, int last_s, int last_k, int rings,
                                              float max_r, std::uint32_t cells) {
    for (std::size_t i = 0; i < n; ++i) {
      const int s = std::min(static_cast<int>(az[i] * sector_scale), last_s);
      const float r = rg[i];
      const bool far = r >= max_r;
      // r clamped before the conversion so a far point's ring stays representable.
      const int k = std::min(static_cast<int>(std::min(r, max_r) * inv_rw), last_k);
      const int near_c = s * rings + k, far_c = s * rings + last_k;
      const std::uint32_t c = far ? cells + static_cast<std::uint32_t>(far_c) : static_cast<std::uint32_t>(near_c);
      out[i] = valid[i] ? c : 2 * cells;
    }
  }
};

class FixedHeight final : public GroundRemover {
 public:
  explicit FixedHeight(const core::GroundRemovalConfig& c) : thr_(static_cast<float>(c.fixed_height_threshold)) {}
  std::string_view name() const override { return "fixed_height"; }
  void classify(const core::LabeledCloud& cloud, const SweepGeometry& geo, std::vector<std::uint8_t>& ground) override {
    ground.assign(cloud.size(), 0);
    for (std::size_t i = 0; i < cloud.size(); ++i) ground[i] = geo.valid[i] && cloud.z[i] < thr_;
  }

 private:
  float thr_;
};

// Oracle: the point labels themselves (ground classes and curbs).
class FromLabels final : public GroundRemover {
 public:
  std::string_view name() const override { return "labels"; }
  void classify(const core::LabeledCloud& cloud, const SweepGeometry& geo, std::vector<std::uint8_t>& ground) override {
    ground.assign(cloud.size(), 0);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto l = cloud.label[i];
      const bool g = l < core::kNumFineClasses &&
                     (core::isGround(static_cast<core::FineClass>(l)) || l == static_cast<int>(core::FineClass::kCurb));
      ground[i] = geo.valid[i] && g;
    }
  }
};

}  // namespace

std::unique_ptr<GroundRemover> makeGroundRemover(const core::GroundRemovalConfig& cfg) {
  switch (cfg.method) {
    case core::GroundMethod::kRegionGrowing:
      return std::make_unique<RegionGrowing>(cfg);
    case core::GroundMethod::kFixedHeight:
      return std::make_unique<FixedHeight>(cfg);
    case core::GroundMethod::kLabels:
      return std::make_unique<FromLabels>();
  }
  throw core::Error("grid::makeGroundRemover(...) : unknown method " + std::to_string(static_cast<int>(cfg.method)));
}

std::vector<std::uint8_t> removeGround(const core::LabeledCloud& cloud, const core::GroundRemovalConfig& cfg) {
  SweepGeometry geo;
  geo.compute(cloud, 0.f, 0.f);
  std::vector<std::uint8_t> g;
  makeGroundRemover(cfg)->classify(cloud, geo, g);
  return g;
}

GroundMetrics& GroundMetrics::operator+=(const GroundMetrics& o) {
  tp += o.tp;
  fp += o.fp;
  fn += o.fn;
  tn += o.tn;
  ignored += o.ignored;
  return *this;
}

GroundMetrics groundMetrics(const core::LabeledCloud& cloud, const std::vector<std::uint8_t>& ground,
                            const core::GridSpec* spec) {
  if (ground.size() != cloud.size()) {
    throw core::Error("grid::groundMetrics(...) : " + std::to_string(ground.size()) + " flags for " +
                      std::to_string(cloud.size()) + " points");
  }
  GroundMetrics m;
  const auto curb = static_cast<std::uint16_t>(core::FineClass::kCurb);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const bool finite = std::isfinite(cloud.x[i]) && std::isfinite(cloud.y[i]) && std::isfinite(cloud.z[i]);
    if (!finite || cloud.label[i] == curb) {
      ++m.ignored;
      continue;
    }
    if (spec && !spec->cell(cloud.x[i], cloud.y[i])) continue;
    const auto l = cloud.label[i];
    const bool truth = l < core::kNumFineClasses && core::isGround(static_cast<core::FineClass>(l));
    const bool pred = ground[i] != 0;
    m.tp += truth && pred;
    m.fp += !truth && pred;
    m.fn += truth && !pred;
    m.tn += !truth && !pred;
  }
  return m;
}

}  // namespace ogm::grid
