// Semantic forecast accuracy / IoU against semantic persistence on hand-computed grids.
#include <gtest/gtest.h>

#include <vector>

#include "core/error.hpp"
#include "eval/semantic_metrics.hpp"

using ogm::core::LabelVariant;
using ogm::eval::SemanticAccumulator;

namespace {
ogm::core::GridSpec spec2x2() {
  ogm::core::GridSpec s;
  s.rows = s.cols = 2;
  s.resolution = 1.0;
  return s;
}
}  // namespace

TEST(ArgmaxLabels, PicksTheMostProbableClassAndTheLowerIdOnTies) {
  // 1 step, 3 classes, 2 cells: cell 0 -> class 2; cell 1: classes 0 and 1 tie -> 0
  const std::vector<float> p = {0.1f, 0.5f, 0.2f, 0.5f, 0.7f, 0.0f};
  EXPECT_EQ(ogm::eval::argmaxLabels(p.data(), 1, 3, 2), (std::vector<std::uint8_t>{2, 0}));
  EXPECT_THROW(ogm::eval::argmaxLabels(nullptr, 1, 3, 2), ogm::core::Error);
}

TEST(ArgmaxLabels, FirstClassOneLeavesOutUnobserved) {
  // the same planes: cell 1's tie between "unobserved" and class 1 now goes to class 1
  const std::vector<float> p = {0.1f, 0.5f, 0.2f, 0.5f, 0.7f, 0.0f};
  EXPECT_EQ(ogm::eval::argmaxLabels(p.data(), 1, 3, 2, 1), (std::vector<std::uint8_t>{2, 1}));
  EXPECT_THROW(ogm::eval::argmaxLabels(p.data(), 1, 3, 2, 3), ogm::core::Error);
}

TEST(SemanticAccumulator, ObservedClassScoresAgainstTheLatestObservation) {
  SemanticAccumulator acc(spec2x2(), 1, LabelVariant::kFull);
  // ground truth: unobserved, car, road, road; without "unobserved" the model says car, car,
  // road, road; the latest observations: building, car, building, road
  const std::vector<std::uint8_t> gt = {0, 1, 8, 8}, last = {0, 0, 8, 8}, pred = {0, 0, 8, 8};
  const std::vector<std::uint8_t> pred_obs = {1, 1, 8, 8}, latest = {6, 1, 6, 8};
  acc.add(gt.data(), last.data(), pred.data(), pred_obs.data(), latest.data());
  auto s = acc.summary();
  ASSERT_TRUE(s.has_observed_only);
  EXPECT_DOUBLE_EQ(s.model.accuracy[0], 2.0 / 3.0);  // its "unobserved" at the car is a miss
  EXPECT_DOUBLE_EQ(s.model_observed.accuracy[0], 1.0);
  EXPECT_DOUBLE_EQ(s.persistence.iou[1][0], 0.0);                 // the last frame missed the car
  EXPECT_DOUBLE_EQ(s.persistence_latest.accuracy[0], 2.0 / 3.0);  // the road cell seen as building
  EXPECT_DOUBLE_EQ(s.persistence_latest.iou[1][0], 1.0);
  EXPECT_DOUBLE_EQ(s.persistence_latest.iou[6][0], 0.0);
  EXPECT_DOUBLE_EQ(s.persistence_latest.iou[8][0], 1.0 / 2.0);
  // a sample added without them: the observed-class scores no longer cover every sample
  acc.add(gt.data(), last.data(), pred.data());
  EXPECT_FALSE(acc.summary().has_observed_only);
  EXPECT_THROW(acc.add(gt.data(), last.data(), pred.data(), pred_obs.data(), nullptr), ogm::core::Error);
  const std::vector<std::uint8_t> bad = {1, 12, 8, 8};  // id 12 at an observed cell
  EXPECT_THROW(acc.add(gt.data(), last.data(), pred.data(), bad.data(), latest.data()), ogm::core::Error);
}

TEST(SemanticAccumulator, AccuracyAndIouOnObservedCellsOnly) {
  SemanticAccumulator acc(spec2x2(), 1, LabelVariant::kFull);
  // ground truth: unobserved, car, road, road; the model: car, car, car, road
  const std::vector<std::uint8_t> gt = {0, 1, 8, 8}, last = {0, 8, 8, 8}, pred = {1, 1, 1, 8};
  acc.add(gt.data(), last.data(), pred.data());
  const auto s = acc.summary();
  EXPECT_EQ(s.samples, 1u);
  EXPECT_EQ(s.classes, 12);
  EXPECT_EQ(s.class_names[1], "car");
  // the unobserved cell does not count, even though the model put a car there
  EXPECT_DOUBLE_EQ(s.model.accuracy[0], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.model.iou[1][0], 1.0 / 2.0);  // TP 1, FP 1 (the road cell)
  EXPECT_DOUBLE_EQ(s.model.iou[8][0], 1.0 / 2.0);  // TP 1, FN 1
  EXPECT_DOUBLE_EQ(s.model.miou[0], 0.5);
  EXPECT_EQ(s.model.iou[6][0], -1.0);  // building occurs in neither
  // persistence predicts road everywhere observed: the car is lost
  EXPECT_DOUBLE_EQ(s.persistence.accuracy[0], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.persistence.iou[1][0], 0.0);
  EXPECT_DOUBLE_EQ(s.persistence.iou[8][0], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.persistence.miou[0], 1.0 / 3.0);
}

TEST(SemanticAccumulator, RemapsTheGroundTruthToTheVariant) {
  SemanticAccumulator acc(spec2x2(), 2, LabelVariant::kBinary);
  // step 0: car, other vehicle, road, building -> vehicle, vehicle, others, others
  // step 1: all pedestrians -> others
  const std::vector<std::uint8_t> gt = {1, 2, 8, 6, 4, 4, 4, 4}, last = {1, 1, 8, 8};
  const std::vector<std::uint8_t> pred = {1, 1, 2, 2, 2, 2, 2, 1};
  acc.add(gt.data(), last.data(), pred.data());
  const auto s = acc.summary();
  EXPECT_EQ(s.variant, "binary");
  EXPECT_EQ(s.class_names, (std::vector<std::string>{"unobserved", "vehicle", "others"}));
  EXPECT_DOUBLE_EQ(s.model.accuracy[0], 1.0);
  EXPECT_DOUBLE_EQ(s.model.accuracy[1], 0.75);
  EXPECT_DOUBLE_EQ(s.model.iou[1][1], 0.0);  // vehicle predicted once, never there: FP only
  EXPECT_DOUBLE_EQ(s.model.accuracy_all, 7.0 / 8.0);
  EXPECT_DOUBLE_EQ(s.model.iou_all[1], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.persistence.accuracy[1], 0.5);  // last observed: vehicle, vehicle, others, others
  const std::vector<std::uint8_t> bad = {3, 1, 1, 1, 1, 1, 1, 1};
  EXPECT_THROW(acc.add(gt.data(), last.data(), bad.data()), ogm::core::Error);  // 3 >= K = 3
}

TEST(SemanticAccumulator, MergeEqualsOneAccumulator) {
  const std::vector<std::uint8_t> gt1 = {1, 1, 8, 8}, gt2 = {8, 8, 1, 6}, last = {1, 8, 8, 6};
  const std::vector<std::uint8_t> p1 = {1, 8, 8, 8}, p2 = {8, 1, 1, 6};
  SemanticAccumulator all(spec2x2(), 1, LabelVariant::kFull), a(spec2x2(), 1, LabelVariant::kFull),
      b(spec2x2(), 1, LabelVariant::kFull);
  all.add(gt1.data(), last.data(), p1.data());
  all.add(gt2.data(), last.data(), p2.data());
  a.add(gt1.data(), last.data(), p1.data());
  b.add(gt2.data(), last.data(), p2.data());
  a.merge(b);
  const auto x = all.summary(), y = a.summary();
  EXPECT_EQ(y.samples, 2u);
  EXPECT_DOUBLE_EQ(x.model.miou_all, y.model.miou_all);
  EXPECT_DOUBLE_EQ(x.persistence.accuracy_all, y.persistence.accuracy_all);
  SemanticAccumulator other(spec2x2(), 1, LabelVariant::kFour);
  EXPECT_THROW(a.merge(other), ogm::core::Error);
  EXPECT_THROW(SemanticAccumulator(spec2x2(), 0, LabelVariant::kFull), ogm::core::Error);
}
