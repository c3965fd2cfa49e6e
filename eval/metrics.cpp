#include "eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"

namespace ogm::eval {

void pignistic(const float* eogm, std::size_t cells, float* out) {
  const float* mo = eogm;
  const float* me = eogm + cells;
  for (std::size_t i = 0; i < cells; ++i) out[i] = 0.5f * (1.f - me[i]) + 0.5f * mo[i];
}

namespace {

// IS class of a p(O) value: 0 occupied, 1 unknown, 2 free (PAPER.md thresholds).
inline int isClass(float p, const core::MetricsConfig& cfg) {
  if (p >= cfg.is_occupied) return 0;
  if (p < cfg.is_free) return 2;
  return 1;
}

// Exact L1 distance transform (two passes, 4-neighbourhood, unit steps: exact for the
// Manhattan metric): dist[i] = L1 distance from cell i to the nearest cell with
// cls[i] == c. Requires at least one such cell.
void l1DistanceTransform(const std::uint8_t* cls, std::uint8_t c, int rows, int cols, std::int32_t* dist) {
  const std::int32_t inf = rows + cols + 1;
  for (int r = 0; r < rows; ++r) {
    std::int32_t* d = dist + static_cast<std::size_t>(r) * cols;
    const std::uint8_t* k = cls + static_cast<std::size_t>(r) * cols;
    const std::int32_t* up = r ? d - cols : nullptr;
    std::int32_t left = inf;
    for (int x = 0; x < cols; ++x) {
      std::int32_t v = k[x] == c ? 0 : inf;
      v = std::min(v, left + 1);
      if (up) v = std::min(v, up[x] + 1);
      d[x] = v;
      left = v;
    }
  }
  for (int r = rows - 1; r >= 0; --r) {
    std::int32_t* d = dist + static_cast<std::size_t>(r) * cols;
    const std::int32_t* down = r + 1 < rows ? d + cols : nullptr;
    std::int32_t right = inf;
    for (int x = cols - 1; x >= 0; --x) {
      std::int32_t v = std::min(d[x], right + 1);
      if (down) v = std::min(v, down[x] + 1);
      d[x] = v;
      right = v;
    }
  }
}

}  // namespace

ImageSimilarity imageSimilarity(const float* p_gt, const float* p_pred, int rows, int cols,
                                const core::MetricsConfig& cfg) {
  thread_local std::vector<std::uint8_t> cg, cp;
  thread_local std::vector<std::int32_t> dist;
  const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  cg.resize(n);
  cp.resize(n);
  dist.resize(n);
  int count_gt[3] = {0, 0, 0}, count_pred[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    cg[i] = static_cast<std::uint8_t>(isClass(p_gt[i], cfg));
    cp[i] = static_cast<std::uint8_t>(isClass(p_pred[i], cfg));
    ++count_gt[cg[i]];
    ++count_pred[cp[i]];
  }
  ImageSimilarity out;
  const double missing = rows + cols;  // H + W for a class missing from either map
  // mean of dist over the class-c cells of `from`
  auto meanOver = [&](const std::vector<std::uint8_t>& from, std::uint8_t c, int count) {
    std::int64_t sum = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (from[i] == c) sum += dist[i];
    return static_cast<double>(sum) / count;
  };
  for (int c = 0; c < 3; ++c) {
    const auto uc = static_cast<std::uint8_t>(c);
    out.missing_in_pred[c] = count_gt[c] > 0 && count_pred[c] == 0;
    if (count_gt[c] == 0 || count_pred[c] == 0) {
      out.gt_to_pred[c] = missing;
      out.pred_to_gt[c] = missing;
    } else {
      // distance of every cell to pred's nearest class-c cell, averaged over gt's class-c cells
      l1DistanceTransform(cp.data(), uc, rows, cols, dist.data());
      out.gt_to_pred[c] = meanOver(cg, uc, count_gt[c]);
      l1DistanceTransform(cg.data(), uc, rows, cols, dist.data());
      out.pred_to_gt[c] = meanOver(cp, uc, count_pred[c]);
    }
    out.total += out.gt_to_pred[c] + out.pred_to_gt[c];
  }
  return out;
}

ImageSimilarity imageSimilarityBruteForce(const float* p_gt, const float* p_pred, int rows, int cols,
                                          const core::MetricsConfig& cfg) {
  const int n = rows * cols;
  auto dir = [&](const float* a, const float* b, int c) {
    double sum = 0;
    int count = 0;
    bool b_has = false;
    for (int j = 0; j < n; ++j) b_has |= isClass(b[j], cfg) == c;
    for (int i = 0; i < n; ++i) {
      if (isClass(a[i], cfg) != c) continue;
      ++count;
      int best = std::numeric_limits<int>::max();
      for (int j = 0; j < n; ++j)
        if (isClass(b[j], cfg) == c)
          best = std::min(best, std::abs(i / cols - j / cols) + std::abs(i % cols - j % cols));
      sum += best;
    }
    if (count == 0 || !b_has) return static_cast<double>(rows + cols);
    return sum / count;
  };
  ImageSimilarity out;
  for (int c = 0; c < 3; ++c) {
    bool gt_has = false, pred_has = false;
    for (int j = 0; j < n; ++j) {
      gt_has |= isClass(p_gt[j], cfg) == c;
      pred_has |= isClass(p_pred[j], cfg) == c;
    }
    out.missing_in_pred[c] = gt_has && !pred_has;
    out.gt_to_pred[c] = dir(p_gt, p_pred, c);
    out.pred_to_gt[c] = dir(p_pred, p_gt, c);
    out.total += out.gt_to_pred[c] + out.pred_to_gt[c];
  }
  return out;
}

Stat Moments::stat() const {
  Stat s;
  s.n = n;
  if (n == 0) return s;
  s.mean = sum / static_cast<double>(n);
  if (n > 1) {
    const double var = std::max(0.0, (sum_sq - static_cast<double>(n) * s.mean * s.mean) / static_cast<double>(n - 1));
    s.sem = std::sqrt(var / static_cast<double>(n));
  }
  return s;
}

double Persistence::semRate() const {
  if (!seen) return 0.0;
  const double r = rate();
  return std::sqrt(r * (1.0 - r) / static_cast<double>(seen));
}

double OccupiedCells::recall(int dynamic) const {
  const auto d = static_cast<std::size_t>(dynamic != 0);
  return gt[d] ? static_cast<double>(held[d]) / static_cast<double>(gt[d]) : -1.0;
}

double OccupiedCells::meanPredMo(int dynamic) const {
  const auto d = static_cast<std::size_t>(dynamic != 0);
  return gt[d] ? pred_mo[d] / static_cast<double>(gt[d]) : -1.0;
}

double OccupiedCells::precision() const {
  return predicted ? static_cast<double>(correct) / static_cast<double>(predicted) : -1.0;
}

void OccupiedCells::add(const OccupiedCells& o) {
  for (std::size_t d = 0; d < 2; ++d) {
    gt[d] += o.gt[d];
    held[d] += o.held[d];
    pred_mo[d] += o.pred_mo[d];
  }
  predicted += o.predicted;
  correct += o.correct;
}

OccupiedCells MetricsSummary::occupiedTotal() const {
  OccupiedCells t;
  for (const auto& o : occupied) t.add(o);
  return t;
}

Persistence MetricsSummary::persistenceTotal(int cls) const {
  Persistence t;
  for (const auto& p : persistence.at(static_cast<std::size_t>(cls))) {
    t.seen += p.seen;
    t.held += p.held;
  }
  return t;
}

MetricsAccumulator::MetricsAccumulator(const core::GridSpec& spec, int steps, const core::MetricsConfig& cfg)
    : spec_(spec), steps_(steps), cfg_(cfg) {
  spec_.validate();
  if (steps < 1) throw core::Error("MetricsAccumulator: steps must be >= 1, got " + std::to_string(steps));
  if (!(cfg.persistence_threshold > 0.5f) || cfg.persistence_threshold > 1.f)
    throw core::Error("MetricsAccumulator: persistence threshold must be in (0.5, 1] (unknown is 0.5), got " +
                      std::to_string(cfg.persistence_threshold));
  if (!(cfg.is_free < cfg.is_occupied))
    throw core::Error("MetricsAccumulator: IS thresholds need free < occupied, got " + std::to_string(cfg.is_free) +
                      " / " + std::to_string(cfg.is_occupied));
  const auto n = static_cast<std::size_t>(steps);
  mse_step_.resize(n);
  is_step_.resize(n);
  dyn_step_.resize(n);
  mse_cell_.resize(n);
  dyn_cell_.resize(n);
  occ_.resize(n);
  for (auto& v : pers_) v.resize(n);
  p_gt_.resize(spec_.cellCount());
  p_pred_.resize(spec_.cellCount());
}

SampleScores MetricsAccumulator::add(const SampleView& s) {
  if (!s.gt_eogm || !s.pred_eogm || !s.dynamic_mask)
    throw core::Error("MetricsAccumulator::add: ground truth, prediction and dynamic mask are required");
  if (s.agents && s.max_agents < 0)
    throw core::Error("MetricsAccumulator::add: max_agents must be >= 0, got " + std::to_string(s.max_agents));
  const std::size_t cells = spec_.cellCount();
  const int rows = spec_.rows, cols = spec_.cols;
  double mse_sum = 0, is_sum = 0, dyn_sum = 0;
  for (int k = 0; k < steps_; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    pignistic(s.gt_eogm + ks * 2 * cells, cells, p_gt_.data());
    pignistic(s.pred_eogm + ks * 2 * cells, cells, p_pred_.data());
    const std::uint8_t* mask = s.dynamic_mask + ks * cells;
    const float* pred_mo = s.pred_eogm + ks * 2 * cells;  // the m(O) plane
    OccupiedCells& oc = occ_[ks];
    // MSE of p(O) and dynamic MSE (both p(O) times the ground-truth dynamic mask).
    double se = 0, se2 = 0, de = 0, de2 = 0;
    for (std::size_t i = 0; i < cells; ++i) {
      const bool gt_occ = p_gt_[i] >= cfg_.is_occupied, pred_occ = p_pred_[i] >= cfg_.is_occupied;
      if (gt_occ) {
        const std::size_t d = mask[i] ? 1 : 0;
        ++oc.gt[d];
        oc.held[d] += pred_occ;
        oc.pred_mo[d] += static_cast<double>(pred_mo[i]);
      }
      if (pred_occ) {
        ++oc.predicted;
        oc.correct += gt_occ;
      }
      const double d = static_cast<double>(p_gt_[i]) - static_cast<double>(p_pred_[i]);
      const double e = d * d;
      se += e;
      se2 += e * e;
      if (mask[i]) {
        de += e;
        de2 += e * e;
      }
    }
    const double mse = se / static_cast<double>(cells), dyn = de / static_cast<double>(cells);
    mse_step_[ks].add(mse);
    dyn_step_[ks].add(dyn);
    mse_cell_[ks].sum += se;
    mse_cell_[ks].sum_sq += se2;
    mse_cell_[ks].n += cells;
    dyn_cell_[ks].sum += de;
    dyn_cell_[ks].sum_sq += de2;
    dyn_cell_[ks].n += cells;
    const ImageSimilarity sim = imageSimilarity(p_gt_.data(), p_pred_.data(), rows, cols, cfg_);
    const double is = sim.total;
    is_step_[ks].add(is);
    for (std::size_t c = 0; c < 3; ++c) is_missing_[c] += sim.missing_in_pred[c];
    mse_sum += mse;
    is_sum += is;
    dyn_sum += dyn;

    if (!s.agents) continue;
    // Object persistence: every moving agent the ground truth sees at this horizon.
    for (int m = 0; m < s.max_agents; ++m) {
      const std::size_t am = ks * static_cast<std::size_t>(s.max_agents) + static_cast<std::size_t>(m);
      if (s.agents_valid && !s.agents_valid[am]) continue;
      const float* a = s.agents + am * 8;
      const int cls = static_cast<int>(std::lround(a[1]));
      if (cls < 0 || cls >= core::kNumAgentClasses)
        throw core::Error("MetricsAccumulator::add: agent class " + std::to_string(a[1]) + " out of range [0, " +
                          std::to_string(core::kNumAgentClasses - 1) + "]");
      const bool vehicle =
          cls == static_cast<int>(core::AgentClass::kCar) || cls == static_cast<int>(core::AgentClass::kOtherVehicle);
      if (!(std::abs(a[7]) > (vehicle ? cfg_.moving_speed_vehicle : cfg_.moving_speed_other))) continue;
      const double cx = a[2], cy = a[3], yaw = a[4];
      const double hl = 0.5 * (a[5] + cfg_.persistence_box_margin), hw = 0.5 * (a[6] + cfg_.persistence_box_margin);
      const double ca = std::cos(yaw), sa = std::sin(yaw);
      auto inside = [&](double x, double y) {
        const double dx = x - cx, dy = y - cy;
        return std::abs(dx * ca + dy * sa) <= hl && std::abs(-dx * sa + dy * ca) <= hw;
      };
      if (cfg_.exclude_ego && inside(0.0, 0.0)) continue;
      // cells whose centres lie in the (enlarged) box
      const double ext = std::abs(hl * ca) + std::abs(hw * sa), eyt = std::abs(hl * sa) + std::abs(hw * ca);
      const double res = spec_.resolution;
      const int c0 = std::max(0, static_cast<int>(std::floor(cols / 2.0 + (cx - ext) / res)));
      const int c1 = std::min(cols - 1, static_cast<int>(std::floor(cols / 2.0 + (cx + ext) / res)));
      const int r0 = std::max(0, static_cast<int>(std::floor(rows / 2.0 - (cy + eyt) / res)));
      const int r1 = std::min(rows - 1, static_cast<int>(std::floor(rows / 2.0 - (cy - eyt) / res)));
      int seen = 0, held = 0;
      for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c) {
          const Eigen::Vector2d ctr = spec_.cellCentre(r, c);
          if (!inside(ctr.x(), ctr.y())) continue;
          const std::size_t i = spec_.index(r, c);
          if (p_gt_[i] < cfg_.persistence_seen) continue;
          ++seen;
          held += p_pred_[i] > cfg_.persistence_threshold;
        }
      if (seen < cfg_.persistence_min_cells) continue;
      auto& p = pers_[static_cast<std::size_t>(cls)][ks];
      ++p.seen;
      p.held += static_cast<double>(held) >= cfg_.persistence_fraction * static_cast<double>(seen);
    }
  }
  const SampleScores scores{mse_sum / steps_, is_sum / steps_, dyn_sum / steps_};
  mse_all_.add(scores.mse);
  is_all_.add(scores.is);
  dyn_all_.add(scores.dynamic_mse);
  ++samples_;
  return scores;
}

void MetricsAccumulator::merge(const MetricsAccumulator& o) {
  if (o.spec_ != spec_ || o.steps_ != steps_)
    throw core::Error("MetricsAccumulator::merge: " + o.spec_.str() + " x " + std::to_string(o.steps_) +
                      " steps does not match " + spec_.str() + " x " + std::to_string(steps_));
  for (std::size_t k = 0; k < static_cast<std::size_t>(steps_); ++k) {
    mse_step_[k].add(o.mse_step_[k]);
    is_step_[k].add(o.is_step_[k]);
    dyn_step_[k].add(o.dyn_step_[k]);
    mse_cell_[k].add(o.mse_cell_[k]);
    dyn_cell_[k].add(o.dyn_cell_[k]);
    occ_[k].add(o.occ_[k]);
    for (std::size_t c = 0; c < pers_.size(); ++c) {
      pers_[c][k].seen += o.pers_[c][k].seen;
      pers_[c][k].held += o.pers_[c][k].held;
    }
  }
  mse_all_.add(o.mse_all_);
  is_all_.add(o.is_all_);
  for (std::size_t c = 0; c < 3; ++c) is_missing_[c] += o.is_missing_[c];
  dyn_all_.add(o.dyn_all_);
  samples_ += o.samples_;
}

MetricsSummary MetricsAccumulator::summary() const {
  MetricsSummary s;
  s.samples = samples_;
  s.steps = steps_;
  Moments mse_cells, dyn_cells;
  for (std::size_t k = 0; k < static_cast<std::size_t>(steps_); ++k) {
    s.mse.per_step.push_back(mse_step_[k].stat());
    s.is.per_step.push_back(is_step_[k].stat());
    s.dynamic_mse.per_step.push_back(dyn_step_[k].stat());
    s.mse.per_step_cellwise.push_back(mse_cell_[k].stat());
    s.dynamic_mse.per_step_cellwise.push_back(dyn_cell_[k].stat());
    mse_cells.add(mse_cell_[k]);
    dyn_cells.add(dyn_cell_[k]);
  }
  s.mse.overall = mse_all_.stat();
  s.is.overall = is_all_.stat();
  s.dynamic_mse.overall = dyn_all_.stat();
  s.mse.cellwise = mse_cells.stat();
  s.dynamic_mse.cellwise = dyn_cells.stat();
  s.persistence = pers_;
  s.occupied = occ_;
  const double frames = static_cast<double>(samples_) * static_cast<double>(steps_);
  for (std::size_t c = 0; c < 3; ++c)
    s.is_missing_in_pred[c] = samples_ ? static_cast<double>(is_missing_[c]) / frames : 0.0;
  return s;
}

}  // namespace ogm::eval
