#include "eval/semantic_metrics.hpp"

#include "core/error.hpp"

namespace ogm::eval {

std::vector<std::uint8_t> argmaxLabels(const float* probs, int steps, int classes, std::size_t cells, int first_class) {
  if (!probs) throw core::Error("argmaxLabels: null probabilities");
  if (classes < 1 || classes > 255) throw core::Error("argmaxLabels: " + std::to_string(classes) + " classes");
  if (first_class < 0 || first_class >= classes)
    throw core::Error("argmaxLabels: first class " + std::to_string(first_class) + " of " + std::to_string(classes));
  std::vector<std::uint8_t> out(static_cast<std::size_t>(steps) * cells, static_cast<std::uint8_t>(first_class));
  std::vector<float> best(cells);
  for (int t = 0; t < steps; ++t) {
    const float* f = probs + static_cast<std::size_t>(t) * static_cast<std::size_t>(classes) * cells;
    std::uint8_t* o = out.data() + static_cast<std::size_t>(t) * cells;
    const float* first = f + static_cast<std::size_t>(first_class) * cells;
    best.assign(first, first + cells);
    for (int c = first_class + 1; c < classes; ++c) {
      const float* plane = f + static_cast<std::size_t>(c) * cells;
      for (std::size_t i = 0; i < cells; ++i)
        if (plane[i] > best[i]) {
          best[i] = plane[i];
          o[i] = static_cast<std::uint8_t>(c);
        }
    }
  }
  return out;
}

SemanticAccumulator::SemanticAccumulator(const core::GridSpec& spec, int steps, core::LabelVariant variant)
    : spec_(spec), steps_(steps), k_(core::numClasses(variant)), variant_(variant), table_(core::remapTable(variant)) {
  if (spec.rows <= 0 || spec.cols <= 0) throw core::Error("SemanticAccumulator: invalid grid " + spec.str());
  if (steps < 1) throw core::Error("SemanticAccumulator: steps = " + std::to_string(steps) + " (need >= 1)");
  const auto kk = static_cast<std::size_t>(k_) * static_cast<std::size_t>(k_);
  conf_.assign(static_cast<std::size_t>(steps), std::vector<std::uint64_t>(kk, 0));
  conf_persist_ = conf_observed_ = conf_latest_ = conf_;
}

void SemanticAccumulator::add(const std::uint8_t* gt_smgm, const std::uint8_t* last_observed, const std::uint8_t* pred,
                              const std::uint8_t* pred_observed, const std::uint8_t* latest_observed) {
  if (!gt_smgm || !last_observed || !pred) throw core::Error("SemanticAccumulator::add: null array");
  if (!pred_observed != !latest_observed)
    throw core::Error(
        "SemanticAccumulator::add: give both the observed-class labels and the latest observation, "
        "or neither");
  const auto& table = table_;
  const std::size_t cells = spec_.cellCount(), k = static_cast<std::size_t>(k_);
  for (int t = 0; t < steps_; ++t) {
    const std::uint8_t* g = gt_smgm + static_cast<std::size_t>(t) * cells;
    const std::uint8_t* p = pred + static_cast<std::size_t>(t) * cells;
    auto& conf = conf_[static_cast<std::size_t>(t)];
    auto& confp = conf_persist_[static_cast<std::size_t>(t)];
    for (std::size_t i = 0; i < cells; ++i) {
      const std::uint8_t gi = table[g[i]];
      if (gi == 0) continue;  // unobserved in the ground truth: not scored
      if (p[i] >= k)
        throw core::Error("SemanticAccumulator::add: predicted id " + std::to_string(p[i]) +
                          " >= K = " + std::to_string(k) + " (" + std::string(core::variantName(variant_)) + ")");
      ++conf[gi * k + p[i]];
      ++confp[gi * k + table[last_observed[i]]];
    }
    if (pred_observed) {
      const std::uint8_t* po = pred_observed + static_cast<std::size_t>(t) * cells;
      auto& confo = conf_observed_[static_cast<std::size_t>(t)];
      auto& confl = conf_latest_[static_cast<std::size_t>(t)];
      for (std::size_t i = 0; i < cells; ++i) {
        const std::uint8_t gi = table[g[i]];
        if (gi == 0) continue;
        if (po[i] >= k)
          throw core::Error("SemanticAccumulator::add: predicted id " + std::to_string(po[i]) +
                            " >= K = " + std::to_string(k) + " (" + std::string(core::variantName(variant_)) + ")");
        ++confo[gi * k + po[i]];
        ++confl[gi * k + table[latest_observed[i]]];
      }
    }
  }
  ++samples_;
  if (pred_observed) ++samples_observed_;
}

void SemanticAccumulator::merge(const SemanticAccumulator& o) {
  if (o.spec_ != spec_ || o.steps_ != steps_ || o.variant_ != variant_)
    throw core::Error("SemanticAccumulator::merge: accumulators of different grids, steps or label variants (" +
                      spec_.str() + ", " + std::to_string(steps_) + " steps, " +
                      std::string(core::variantName(variant_)) + " vs " + o.spec_.str() + ", " +
                      std::to_string(o.steps_) + " steps, " + std::string(core::variantName(o.variant_)) + ")");
  for (std::size_t t = 0; t < conf_.size(); ++t)
    for (std::size_t j = 0; j < conf_[t].size(); ++j) {
      conf_[t][j] += o.conf_[t][j];
      conf_persist_[t][j] += o.conf_persist_[t][j];
      conf_observed_[t][j] += o.conf_observed_[t][j];
      conf_latest_[t][j] += o.conf_latest_[t][j];
    }
  samples_ += o.samples_;
  samples_observed_ += o.samples_observed_;
}

namespace {

struct Scores {
  double accuracy = -1, miou = -1;
  std::vector<double> iou;
};

// Accuracy and per-class IoU of one confusion matrix (rows = ground truth, columns = prediction).
Scores score(const std::vector<std::uint64_t>& conf, int k) {
  Scores s;
  s.iou.assign(static_cast<std::size_t>(k), -1.0);
  const auto K = static_cast<std::size_t>(k);
  std::uint64_t total = 0, correct = 0;
  for (std::size_t g = 0; g < K; ++g)
    for (std::size_t p = 0; p < K; ++p) {
      total += conf[g * K + p];
      if (g == p) correct += conf[g * K + p];
    }
  if (total > 0) s.accuracy = static_cast<double>(correct) / static_cast<double>(total);
  double sum = 0;
  int n = 0;
  for (std::size_t c = 1; c < K; ++c) {
    std::uint64_t row = 0, col = 0;
    for (std::size_t j = 0; j < K; ++j) {
      row += conf[c * K + j];
      col += conf[j * K + c];
    }
    const std::uint64_t tp = conf[c * K + c], uni = row + col - tp;
    if (uni == 0) continue;
    s.iou[c] = static_cast<double>(tp) / static_cast<double>(uni);
    sum += s.iou[c];
    ++n;
  }
  if (n > 0) s.miou = sum / n;
  return s;
}

SemanticScores scoreAll(const std::vector<std::vector<std::uint64_t>>& conf, int k) {
  SemanticScores out;
  out.iou.assign(static_cast<std::size_t>(k), {});
  std::vector<std::uint64_t> all(conf.front().size(), 0);
  for (const auto& c : conf) {
    const Scores s = score(c, k);
    out.accuracy.push_back(s.accuracy);
    out.miou.push_back(s.miou);
    for (std::size_t j = 0; j < s.iou.size(); ++j) out.iou[j].push_back(s.iou[j]);
    for (std::size_t j = 0; j < all.size(); ++j) all[j] += c[j];
  }
  const Scores s = score(all, k);
  out.accuracy_all = s.accuracy;
  out.miou_all = s.miou;
  out.iou_all = s.iou;
  return out;
}

}  // namespace

SemanticSummary SemanticAccumulator::summary() const {
  SemanticSummary s;
  s.variant = std::string(core::variantName(variant_));
  s.classes = k_;
  s.steps = steps_;
  s.samples = samples_;
  for (int c = 0; c < k_; ++c) s.class_names.emplace_back(core::variantClassName(variant_, c));
  s.model = scoreAll(conf_, k_);
  s.persistence = scoreAll(conf_persist_, k_);
  s.has_observed_only = samples_ > 0 && samples_observed_ == samples_;
  if (s.has_observed_only) {
    s.model_observed = scoreAll(conf_observed_, k_);
    s.persistence_latest = scoreAll(conf_latest_, k_);
  }
  return s;
}

}  // namespace ogm::eval
