#include "predictor/grid/segmentation_noise.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/labels.hpp"
#include "predictor/grid/semantic_grid.hpp"

namespace ogm::grid {
namespace {

constexpr int kK = core::kNumSmgmClasses;

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
// Uniform [0, 1) from (seed, frame, point, stream).
double uniform(std::uint64_t seed, std::uint64_t frame, std::uint64_t i, std::uint64_t stream) {
  const std::uint64_t h = splitmix(splitmix(splitmix(seed ^ (stream << 56)) ^ frame) ^ i);
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

bool prob(double p) { return p >= 0.0 && p <= 1.0; }

}  // namespace

void validateNoise(const core::SegmentationNoiseConfig& c) {
  if (!prob(c.flip_probability) || !prob(c.boundary_probability)) {
    throw core::Error("segmentation noise : flip_probability " + std::to_string(c.flip_probability) +
                      " / boundary_probability " + std::to_string(c.boundary_probability) + " outside [0, 1]");
  }
  if (!(c.boundary_radius >= 0.0)) {
    throw core::Error("segmentation noise : boundary_radius " + std::to_string(c.boundary_radius) + " m is negative");
  }
  if (c.confusion.empty()) return;
  if (c.confusion.size() != static_cast<std::size_t>(kK * kK)) {
    throw core::Error("segmentation noise : confusion matrix has " + std::to_string(c.confusion.size()) +
                      " entries, expected 12 x 12 = 144");
  }
  for (int r = 0; r < kK; ++r) {
    double sum = 0;
    for (int j = 0; j < kK; ++j) {
      const double v = c.confusion[static_cast<std::size_t>(r * kK + j)];
      if (!(v >= 0.0))
        throw core::Error("segmentation noise : confusion[" + std::to_string(r) + "][" + std::to_string(j) +
                          "] = " + std::to_string(v) + " is negative");
      sum += v;
    }
    if (std::abs(sum - 1.0) > 1e-6) {
      throw core::Error("segmentation noise : confusion row " + std::to_string(r) + " sums to " + std::to_string(sum) +
                        ", not 1");
    }
  }
}

void applySegmentationNoise(const core::LabeledCloud& cloud, const core::SegmentationNoiseConfig& cfg,
                            std::uint64_t frame, std::vector<std::uint8_t>& ids) {
  if (!cfg.enabled) return;
  const std::size_t n = ids.size();
  if (n != cloud.size()) {
    throw core::Error("grid::applySegmentationNoise(...) : " + std::to_string(n) + " ids for " +
                      std::to_string(cloud.size()) + " points");
  }
  const std::vector<std::uint8_t> truth = ids;
  const double r2 = cfg.boundary_radius * cfg.boundary_radius;
  const bool has_matrix = !cfg.confusion.empty();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t t = truth[i];
    if (t == 0 || t >= kK) continue;
    // Boundary errors: take a scan-order neighbour's id across a label boundary.
    if (cfg.boundary_probability > 0.0) {
      std::uint8_t other = 0;
      for (std::size_t j : {i - 1, i + 1}) {
        if (j >= n || truth[j] == t || truth[j] == 0) continue;  // i - 1 wraps for i = 0
        const float dx = cloud.x[j] - cloud.x[i], dy = cloud.y[j] - cloud.y[i], dz = cloud.z[j] - cloud.z[i];
        if (dx * dx + dy * dy + dz * dz <= r2) {
          other = truth[j];
          break;
        }
      }
      if (other && uniform(cfg.seed, frame, i, 1) < cfg.boundary_probability) {
        ids[i] = other;
        continue;
      }
    }
    // Confusion.
    const double u = uniform(cfg.seed, frame, i, 2);
    if (has_matrix) {
      double acc = 0;
      std::uint8_t out = t;
      for (int j = 0; j < kK; ++j) {
        acc += cfg.confusion[static_cast<std::size_t>(t * kK + j)];
        if (u < acc) {
          out = static_cast<std::uint8_t>(j);
          break;
        }
      }
      ids[i] = out;
    } else if (u < cfg.flip_probability) {
      // Uniform over the 10 other observed ids 1..11.
      int k = static_cast<int>(uniform(cfg.seed, frame, i, 3) * (kK - 2));
      k = k < kK - 3 ? k : kK - 3;
      const int id = 1 + k;
      ids[i] = static_cast<std::uint8_t>(id >= t ? id + 1 : id);
    }
  }
}

double pointMiou(const std::vector<std::uint8_t>& truth, const std::vector<std::uint8_t>& pred) {
  if (truth.size() != pred.size()) {
    throw core::Error("grid::pointMiou(...) : " + std::to_string(truth.size()) + " true vs " +
                      std::to_string(pred.size()) + " predicted labels");
  }
  std::uint64_t tp[kK] = {}, fp[kK] = {}, fn[kK] = {};
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const int t = truth[i] < kK ? truth[i] : kK - 1, p = pred[i] < kK ? pred[i] : kK - 1;
    if (t == p) {
      ++tp[t];
    } else {
      ++fn[t];
      ++fp[p];
    }
  }
  double sum = 0;
  int classes = 0;
  for (int c = 1; c < kK; ++c) {
    if (tp[c] + fn[c] == 0) continue;  // absent from the truth
    const std::uint64_t d = tp[c] + fp[c] + fn[c];
    sum += static_cast<double>(tp[c]) / static_cast<double>(d);
    ++classes;
  }
  return classes ? sum / classes : 1.0;
}

double segmentationMiou(const std::vector<core::LabeledCloud>& clouds, const core::SegmentationNoiseConfig& cfg_in) {
  core::SegmentationNoiseConfig cfg = cfg_in;
  cfg.enabled = true;
  validateNoise(cfg);
  std::vector<std::uint8_t> truth, pred;
  for (std::size_t f = 0; f < clouds.size(); ++f) {
    std::vector<std::uint8_t> t = pointSmgmIds(clouds[f]);
    std::vector<std::uint8_t> p = t;
    applySegmentationNoise(clouds[f], cfg, f, p);
    truth.insert(truth.end(), t.begin(), t.end());
    pred.insert(pred.end(), p.begin(), p.end());
  }
  return pointMiou(truth, pred);
}

core::SegmentationNoiseConfig calibrateNoise(const std::vector<core::LabeledCloud>& clouds,
                                             core::SegmentationNoiseConfig base, double target, double* achieved,
                                             double* strength) {
  if (!(target > 0.0 && target <= 1.0)) {
    throw core::Error("grid::calibrateNoise(...) : target mIoU " + std::to_string(target) + " outside (0, 1]");
  }
  base.enabled = true;
  validateNoise(base);
  const std::vector<double> matrix = base.confusion;
  auto with = [&](double s) {
    core::SegmentationNoiseConfig c = base;
    if (matrix.empty()) {
      c.flip_probability = s;
    } else {
      for (int r = 0; r < kK; ++r)
        for (int j = 0; j < kK; ++j) {
          const std::size_t k = static_cast<std::size_t>(r * kK + j);
          c.confusion[k] = (1.0 - s) * (r == j ? 1.0 : 0.0) + s * matrix[k];
        }
    }
    return c;
  };
  const double at0 = segmentationMiou(clouds, with(0.0));
  if (at0 < target) {
    throw core::Error("grid::calibrateNoise(...) : boundary errors alone give mIoU " + std::to_string(at0) +
                      ", below the target " + std::to_string(target));
  }
  double lo = 0.0, hi = 1.0, best = 0.0, best_m = at0;
  for (int it = 0; it < 30 && std::abs(best_m - target) > 1e-4; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double m = segmentationMiou(clouds, with(mid));
    if (std::abs(m - target) < std::abs(best_m - target)) {
      best = mid;
      best_m = m;
    }
    if (m > target)
      lo = mid;
    else
      hi = mid;
  }
  if (achieved) *achieved = best_m;
  if (strength) *strength = best;
  return with(best);
}

}  // namespace ogm::grid
