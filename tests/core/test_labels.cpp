#include <gtest/gtest.h>

#include <set>

#include "core/error.hpp"
#include "core/labels.hpp"

using namespace ogm::core;

TEST(Labels, EveryFineClassMapsToAnSmgmIdAndHasAName) {
  std::set<std::string> names;
  for (int i = 0; i < kNumFineClasses; ++i) {
    const FineClass c = fineClassFromId(i);
    const int id = static_cast<int>(toSmgm(c));
    EXPECT_GE(id, 1) << fineClassName(c);  // only "no point" is 0
    EXPECT_LT(id, kNumSmgmClasses) << fineClassName(c);
    names.insert(std::string(fineClassName(c)));
    EXPECT_EQ(fineClassFromName(fineClassName(c)), c);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kNumFineClasses));
  EXPECT_THROW(fineClassFromId(24), Error);
  EXPECT_FALSE(fineClassFromName("spaceship").has_value());
}

TEST(Labels, MapMatchesDesignTable) {
  EXPECT_EQ(toSmgm(FineClass::kCar), SmgmClass::kCar);
  for (auto c :
       {FineClass::kTruck, FineClass::kBus, FineClass::kOtherVehicle, FineClass::kMotorcyclist, FineClass::kMotorcycle})
    EXPECT_EQ(toSmgm(c), SmgmClass::kOtherVehicle);
  EXPECT_EQ(toSmgm(FineClass::kBicycle), SmgmClass::kBicyclist);
  EXPECT_EQ(toSmgm(FineClass::kBicyclist), SmgmClass::kBicyclist);
  EXPECT_EQ(toSmgm(FineClass::kPedestrian), SmgmClass::kPedestrian);
  for (auto c : {FineClass::kSign, FineClass::kTrafficLight, FineClass::kPole, FineClass::kConstructionCone})
    EXPECT_EQ(toSmgm(c), SmgmClass::kTrafficObject);
  EXPECT_EQ(toSmgm(FineClass::kBuilding), SmgmClass::kBuilding);
  EXPECT_EQ(toSmgm(FineClass::kTreeTrunk), SmgmClass::kVegetation);
  EXPECT_EQ(toSmgm(FineClass::kLaneMarker), SmgmClass::kRoad);
  for (auto c : {FineClass::kCurb, FineClass::kSidewalk, FineClass::kWalkable, FineClass::kOtherGround})
    EXPECT_EQ(toSmgm(c), SmgmClass::kUndrivable);
  EXPECT_EQ(toSmgm(FineClass::kEgo), SmgmClass::kEgo);
  EXPECT_EQ(static_cast<int>(FineClass::kEgo), 23);
  EXPECT_EQ(toSmgm(FineClass::kUndefined), SmgmClass::kOthers);
}

TEST(Labels, GroundClasses) {
  EXPECT_TRUE(isGround(FineClass::kRoad));
  EXPECT_TRUE(isGround(FineClass::kSidewalk));
  EXPECT_FALSE(isGround(FineClass::kCurb));
  EXPECT_FALSE(isGround(FineClass::kCar));
}

TEST(Labels, VariantsCollapseCorrectly) {
  EXPECT_EQ(numClasses(LabelVariant::kFull), 12);
  EXPECT_EQ(numClasses(LabelVariant::kFour), 5);
  EXPECT_EQ(numClasses(LabelVariant::kSix), 7);
  EXPECT_EQ(numClasses(LabelVariant::kBinary), 3);
  for (auto v : {LabelVariant::kFull, LabelVariant::kFour, LabelVariant::kSix, LabelVariant::kBinary}) {
    EXPECT_EQ(remap(0, v), 0) << variantName(v);  // 0 stays 0
    for (int id = 0; id < kNumSmgmClasses; ++id) EXPECT_LT(remap(static_cast<std::uint8_t>(id), v), numClasses(v));
    EXPECT_EQ(variantFromName(variantName(v)), v);
  }
  // 4-label: vehicle = car + other vehicle, cyclist, pedestrian, others (ego included).
  EXPECT_EQ(remap(1, LabelVariant::kFour), remap(2, LabelVariant::kFour));
  EXPECT_EQ(remap(3, LabelVariant::kFour), 2);
  EXPECT_EQ(remap(4, LabelVariant::kFour), 3);
  EXPECT_EQ(remap(10, LabelVariant::kFour), 4);
  EXPECT_EQ(remap(8, LabelVariant::kFour), 4);
  // 6-label keeps building and road apart.
  EXPECT_EQ(remap(6, LabelVariant::kSix), 4);
  EXPECT_EQ(remap(8, LabelVariant::kSix), 5);
  EXPECT_EQ(remap(10, LabelVariant::kSix), 6);
  EXPECT_EQ(remap(9, LabelVariant::kSix), 6);
  // binary: vehicle vs. others.
  EXPECT_EQ(remap(2, LabelVariant::kBinary), 1);
  EXPECT_EQ(remap(4, LabelVariant::kBinary), 2);
  EXPECT_EQ(remap(10, LabelVariant::kBinary), 2);
  const auto t = remapTable(LabelVariant::kSix);
  for (int id = 0; id < kNumSmgmClasses; ++id)
    EXPECT_EQ(t[static_cast<std::size_t>(id)], remap(static_cast<std::uint8_t>(id), LabelVariant::kSix));
  EXPECT_THROW(variantFromName("3-label"), Error);
}

TEST(Labels, VariantClassNamesFollowTheRemap) {
  EXPECT_EQ(variantClassName(LabelVariant::kFull, 4), "pedestrian");
  EXPECT_EQ(variantClassName(LabelVariant::kFour, remap(2, LabelVariant::kFour)), "vehicle");
  EXPECT_EQ(variantClassName(LabelVariant::kFour, remap(3, LabelVariant::kFour)), "cyclist");
  EXPECT_EQ(variantClassName(LabelVariant::kSix, remap(6, LabelVariant::kSix)), "building");
  EXPECT_EQ(variantClassName(LabelVariant::kSix, remap(8, LabelVariant::kSix)), "road");
  EXPECT_EQ(variantClassName(LabelVariant::kBinary, remap(9, LabelVariant::kBinary)), "others");
  for (auto v : {LabelVariant::kFull, LabelVariant::kFour, LabelVariant::kSix, LabelVariant::kBinary}) {
    EXPECT_EQ(variantClassName(v, 0), "unobserved") << variantName(v);
    EXPECT_THROW(variantClassName(v, numClasses(v)), Error);
    EXPECT_THROW(variantClassName(v, -1), Error);
  }
}

TEST(LatestObservedLabels, KeepsEachCellsMostRecentObservation) {
  const std::vector<std::uint8_t> frames = {1, 0, 0, /**/ 0, 8, 0, /**/ 6, 0, 0};
  EXPECT_EQ(ogm::core::latestObservedLabels(frames.data(), 3, 3), (std::vector<std::uint8_t>{6, 8, 0}));
  EXPECT_THROW(ogm::core::latestObservedLabels(nullptr, 3, 3), ogm::core::Error);
}
