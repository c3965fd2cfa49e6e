// MSE, dynamic MSE, standard errors and object persistence on hand-computed grids.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "eval/metrics.hpp"

using ogm::core::GridSpec;
using ogm::eval::MetricsAccumulator;
using ogm::eval::Moments;
using ogm::eval::SampleScores;
using ogm::eval::SampleView;

namespace {
GridSpec spec(int n, double res) {
  GridSpec s;
  s.rows = n;
  s.cols = n;
  s.resolution = res;
  return s;
}
}  // namespace

TEST(Moments, StandardErrorOfKnownSample) {
  Moments m;
  for (double v : {1.0, 2.0, 3.0, 4.0}) m.add(v);
  const auto s = m.stat();
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.sem, std::sqrt((1.25 * 4 / 3.0 + 0.25 * 0) / 4.0 * 1.0), 1e-12);  // sd 1.29099 / 2
  EXPECT_NEAR(s.sem, 0.6454972243679028, 1e-12);
  Moments one;
  one.add(3.0);
  EXPECT_EQ(one.stat().sem, 0.0);
}

TEST(Pignistic, UnknownIsHalf) {
  const std::vector<float> e = {0.f, 1.f, 0.f, 0.2f, 0.f, 0.f, 1.f, 0.3f};  // m(O) plane then m(E) plane
  std::vector<float> p(4);
  ogm::eval::pignistic(e.data(), 4, p.data());
  EXPECT_FLOAT_EQ(p[0], 0.5f);
  EXPECT_FLOAT_EQ(p[1], 1.0f);
  EXPECT_FLOAT_EQ(p[2], 0.0f);
  EXPECT_FLOAT_EQ(p[3], 0.5f * 0.7f + 0.1f);
}

TEST(MetricsAccumulator, MseDynamicMseAndCellwiseStderr) {
  // 2 x 2, one step. gt p(O) = 1, 0, 0.5, 0.5; prediction all unknown (0.5).
  MetricsAccumulator acc(spec(2, 1.0), 1);
  const std::vector<float> gt = {1, 0, 0, 0, /* m(E) */ 0, 1, 0, 0};
  const std::vector<float> pred(8, 0.f);
  const std::vector<std::uint8_t> mask = {1, 0, 0, 0};
  SampleView s;
  s.gt_eogm = gt.data();
  s.pred_eogm = pred.data();
  s.dynamic_mask = mask.data();
  const SampleScores one = acc.add(s);
  const auto m = acc.summary();
  EXPECT_EQ(m.samples, 1u);
  EXPECT_DOUBLE_EQ(one.mse, m.mse.overall.mean);  // the sample's own scores, as averaged
  EXPECT_DOUBLE_EQ(one.dynamic_mse, m.dynamic_mse.overall.mean);
  EXPECT_DOUBLE_EQ(one.is, m.is.overall.mean);
  EXPECT_DOUBLE_EQ(m.mse.overall.mean, 0.125);
  EXPECT_DOUBLE_EQ(m.mse.per_step.at(0).mean, 0.125);
  EXPECT_DOUBLE_EQ(m.dynamic_mse.overall.mean, 0.0625);  // only the masked cell: 0.25 / 4
  EXPECT_DOUBLE_EQ(m.mse.cellwise.mean, 0.125);
  EXPECT_NEAR(m.mse.cellwise.sem, std::sqrt(0.0625 / 3.0 / 4.0), 1e-12);  // squared errors .25 .25 0 0
  EXPECT_EQ(m.mse.cellwise.n, 4u);
  EXPECT_NEAR(m.dynamic_mse.cellwise.sem, std::sqrt((0.1875 * 0.1875 + 3 * 0.0625 * 0.0625) / 3.0 / 4.0), 1e-12);
  // IS (H + W = 4): occupied and free missing from the prediction -> 2 x 8; unknown:
  // gt -> pred 0, pred -> gt (1 + 1 + 0 + 0) / 4.
  EXPECT_DOUBLE_EQ(m.is.overall.mean, 16.5);
  EXPECT_DOUBLE_EQ(m.is_missing_in_pred[0], 1.0);  // the one frame lacks occupied and free
  EXPECT_DOUBLE_EQ(m.is_missing_in_pred[1], 0.0);
  EXPECT_DOUBLE_EQ(m.is_missing_in_pred[2], 1.0);
  // occupied cells: only the dynamic cell 0, which the all-unknown prediction does not hold
  const auto oc = m.occupiedTotal();
  EXPECT_EQ(oc.gt[0], 0u);
  EXPECT_EQ(oc.gt[1], 1u);
  EXPECT_EQ(oc.recall(0), -1.0);
  EXPECT_DOUBLE_EQ(oc.recall(1), 0.0);
  EXPECT_DOUBLE_EQ(oc.meanPredMo(1), 0.0);
  EXPECT_EQ(oc.precision(), -1.0);  // the prediction calls nothing occupied
}

TEST(MetricsAccumulator, OccupiedCellRecallPrecisionAndPredictedMo) {
  // 2 x 2, two steps; ground truth at both: cells 0 (dynamic) and 1 (static) occupied,
  // 2 free, 3 unknown. Step 1 predicts m(O) .4 / 1 / 1 / 0 (p(O) .7 / 1 / 1 / .5: cell 1
  // held, cell 0 below 0.85, cell 2 a false occupied); step 2 all unknown.
  MetricsAccumulator a(spec(2, 1.0), 2), b(spec(2, 1.0), 2);
  const std::vector<float> step = {1, 1, 0, 0, /* m(E) */ 0, 0, 1, 0};
  std::vector<float> gt = step;
  gt.insert(gt.end(), step.begin(), step.end());
  std::vector<float> pred = {0.4f, 1, 1, 0, 0, 0, 0, 0};
  pred.resize(16, 0.f);
  const std::vector<std::uint8_t> mask = {1, 0, 0, 0, 1, 0, 0, 0};
  SampleView s;
  s.gt_eogm = gt.data();
  s.pred_eogm = pred.data();
  s.dynamic_mask = mask.data();
  a.add(s);
  const auto m = a.summary();
  ASSERT_EQ(m.occupied.size(), 2u);
  const auto& s1 = m.occupied[0];
  EXPECT_EQ(s1.gt[0], 1u);
  EXPECT_EQ(s1.held[0], 1u);
  EXPECT_EQ(s1.gt[1], 1u);
  EXPECT_EQ(s1.held[1], 0u);
  EXPECT_NEAR(s1.meanPredMo(1), 0.4, 1e-7);
  EXPECT_EQ(s1.predicted, 2u);
  EXPECT_DOUBLE_EQ(s1.precision(), 0.5);
  EXPECT_EQ(m.occupied[1].predicted, 0u);
  EXPECT_EQ(m.occupied[1].precision(), -1.0);
  const auto t = m.occupiedTotal();
  EXPECT_DOUBLE_EQ(t.recall(0), 0.5);
  EXPECT_DOUBLE_EQ(t.meanPredMo(0), 0.5);
  EXPECT_DOUBLE_EQ(t.recall(1), 0.0);
  EXPECT_NEAR(t.meanPredMo(1), 0.2, 1e-7);
  EXPECT_DOUBLE_EQ(t.precision(), 0.5);
  b.add(s);
  a.merge(b);  // counts add up; the shares stay
  const auto t2 = a.summary().occupiedTotal();
  EXPECT_EQ(t2.gt[0], 4u);
  EXPECT_EQ(t2.predicted, 4u);
  EXPECT_DOUBLE_EQ(t2.recall(0), 0.5);
}

TEST(MetricsAccumulator, StderrOverSamplesAndMerge) {
  // Two samples, 2 steps, 1 x 1 grid: squared errors per step (0, 0.25) and (0.25, 0.25).
  MetricsAccumulator a(spec(1, 1.0), 2), b(spec(1, 1.0), 2);
  const std::vector<float> gt1 = {0, 0, 0, 0}, pred1 = {0, 0, 1, 0};  // p: gt .5 .5; pred .5 1
  const std::vector<float> gt2 = {1, 0, 1, 0}, pred2 = {0, 0, 0, 0};  // p: gt 1 1; pred .5 .5
  const std::vector<std::uint8_t> mask = {0, 0};
  SampleView s;
  s.dynamic_mask = mask.data();
  s.gt_eogm = gt1.data();
  s.pred_eogm = pred1.data();
  a.add(s);
  s.gt_eogm = gt2.data();
  s.pred_eogm = pred2.data();
  b.add(s);
  a.merge(b);
  const auto m = a.summary();
  EXPECT_EQ(m.samples, 2u);
  // per-sample means 0.125 and 0.25 -> mean 0.1875, sd 0.0883883, sem 0.0625
  EXPECT_DOUBLE_EQ(m.mse.overall.mean, 0.1875);
  EXPECT_NEAR(m.mse.overall.sem, 0.0625, 1e-12);
  EXPECT_DOUBLE_EQ(m.mse.per_step[0].mean, 0.125);
  EXPECT_DOUBLE_EQ(m.mse.per_step[1].mean, 0.25);
  EXPECT_DOUBLE_EQ(m.mse.per_step[1].sem, 0.0);
  EXPECT_EQ(m.dynamic_mse.overall.mean, 0.0);
  // occupied frames: gt2's two; the prediction has occupied in neither (pred1's step 2
  // does, where gt1 has none) -> 2 of 4 frames lack it; merged counts add up
  EXPECT_DOUBLE_EQ(m.is_missing_in_pred[0], 0.5);
  EXPECT_DOUBLE_EQ(m.is_missing_in_pred[1], 0.25);  // gt1 step 2 unknown, pred1 there occupied
  MetricsAccumulator other(spec(2, 1.0), 2);
  EXPECT_THROW(a.merge(other), ogm::core::Error);
}

TEST(MetricsAccumulator, RejectsPersistenceThresholdAtOrBelowUnknown) {
  ogm::core::MetricsConfig cfg;
  cfg.persistence_threshold = 0.5f;
  EXPECT_THROW(MetricsAccumulator(spec(4, 1.0), 15, cfg), ogm::core::Error);
  EXPECT_THROW(MetricsAccumulator(spec(4, 1.0), 0), ogm::core::Error);
  MetricsAccumulator ok(spec(4, 1.0), 1);
  EXPECT_THROW(ok.add(SampleView{}), ogm::core::Error);
}

namespace {
// 16 x 16 at 0.5 m; cell centres x, y in {..., 1.25, 1.75, 2.25, 2.75, 3.25}.
struct PersistenceCase {
  GridSpec g = spec(16, 0.5);
  std::vector<float> gt, pred;
  std::vector<std::uint8_t> mask;
  std::vector<float> agents;
  std::vector<std::uint8_t> valid;
  PersistenceCase() : gt(2 * 256, 0.f), pred(2 * 256, 0.f), mask(256, 0) {
    for (int i = 0; i < 256; ++i) gt[i] = 1.f;  // ground truth occupied everywhere
  }
  void addAgent(float cls, float x, float y, float len, float wid, float speed, bool ok = true) {
    const float row[8] = {static_cast<float>(valid.size() + 2), cls, x, y, 0.f, len, wid, speed};
    for (float v : row) agents.push_back(v);
    valid.push_back(ok);
  }
  // prediction occupied where the cell centre's x < xmax
  void predOccupiedLeftOf(double xmax) {
    for (int r = 0; r < 16; ++r)
      for (int c = 0; c < 16; ++c)
        if (g.cellCentre(r, c).x() < xmax) pred[g.index(r, c)] = 1.f;
  }
  ogm::eval::MetricsSummary run() {
    MetricsAccumulator acc(g, 1);
    SampleView s;
    s.gt_eogm = gt.data();
    s.pred_eogm = pred.data();
    s.dynamic_mask = mask.data();
    s.agents = agents.data();
    s.agents_valid = valid.data();
    s.max_agents = static_cast<int>(valid.size());
    acc.add(s);
    return acc.summary();
  }
};
}  // namespace

TEST(MetricsAccumulator, ObjectPersistenceHeldOnHalfTheSeenCells) {
  // Car at (2, 2), 2 x 1 m + 0.4 m margin: x in [0.8, 3.2], y in [1.3, 2.7] -> 4 x 2 = 8 cells.
  PersistenceCase pc;
  pc.addAgent(0, 2.f, 2.f, 2.f, 1.f, 5.f);
  pc.predOccupiedLeftOf(2.0);  // columns 1.25, 1.75: 4 of 8 cells -> held
  auto m = pc.run();
  EXPECT_EQ(m.persistence[0][0].seen, 1u);
  EXPECT_EQ(m.persistence[0][0].held, 1u);
  EXPECT_DOUBLE_EQ(m.persistence[0][0].rate(), 1.0);
  PersistenceCase few;
  few.addAgent(0, 2.f, 2.f, 2.f, 1.f, 5.f);
  few.predOccupiedLeftOf(1.5);  // 2 of 8 -> not held
  m = few.run();
  EXPECT_EQ(m.persistence[0][0].seen, 1u);
  EXPECT_EQ(m.persistence[0][0].held, 0u);
}

TEST(MetricsAccumulator, ObjectPersistenceSkipsUnknownSlowUnseenEgoAndInvalid) {
  PersistenceCase pc;                               // prediction all unknown: p(O) = 0.5 is never held
  pc.addAgent(3, 2.f, 2.f, 0.5f, 0.5f, 1.5f);       // moving pedestrian: counts, not held
  pc.addAgent(0, -2.f, -2.f, 4.f, 2.f, 0.5f);       // slow car: not moving
  pc.addAgent(0, 0.f, 0.f, 4.5f, 1.8f, 8.f);        // the ego (box holds the origin)
  pc.addAgent(1, -2.f, 2.f, 4.f, 2.f, 8.f, false);  // invalid slot
  pc.addAgent(2, 30.f, 0.f, 2.f, 1.f, 4.f);         // outside the grid: unseen
  auto m = pc.run();
  EXPECT_EQ(m.persistence[3][0].seen, 1u);
  EXPECT_EQ(m.persistence[3][0].held, 0u);
  EXPECT_DOUBLE_EQ(m.persistence[3][0].rate(), 0.0);
  EXPECT_EQ(m.persistence[0][0].seen, 0u);
  EXPECT_DOUBLE_EQ(m.persistence[0][0].rate(), -1.0);
  EXPECT_EQ(m.persistence[1][0].seen, 0u);
  EXPECT_EQ(m.persistence[2][0].seen, 0u);
  EXPECT_EQ(m.persistenceTotal(3).seen, 1u);
  // ground truth empty under the pedestrian: not seen
  PersistenceCase empty;
  std::fill(empty.gt.begin(), empty.gt.end(), 0.f);
  empty.addAgent(3, 2.f, 2.f, 0.5f, 0.5f, 1.5f);
  EXPECT_EQ(empty.run().persistence[3][0].seen, 0u);
  PersistenceCase bad;
  bad.addAgent(7, 2.f, 2.f, 1.f, 1.f, 3.f);
  EXPECT_THROW(bad.run(), ogm::core::Error);
}
