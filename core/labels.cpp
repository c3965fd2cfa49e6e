#include "core/labels.hpp"

#include "core/error.hpp"

namespace ogm::core {
namespace {
constexpr std::array<std::string_view, kNumFineClasses> kFineNames = {
    "undefined", "car",         "truck",        "bus",           "other_vehicle", "motorcyclist",
    "bicyclist", "pedestrian",  "sign",         "traffic_light", "pole",          "construction_cone",
    "bicycle",   "motorcycle",  "building",     "vegetation",    "tree_trunk",    "curb",
    "road",      "lane_marker", "other_ground", "walkable",      "sidewalk",      "ego"};
constexpr std::array<std::string_view, kNumSmgmClasses> kSmgmNames = {
    "unobserved", "car",        "other_vehicle", "bicyclist",          "pedestrian",  "traffic_object",
    "building",   "vegetation", "road",          "undrivable_surface", "ego_vehicle", "others"};
}  // namespace

std::string_view fineClassName(FineClass c) {
  const auto i = static_cast<std::size_t>(c);
  return i < kFineNames.size() ? kFineNames[i] : "undefined";
}

std::optional<FineClass> fineClassFromName(std::string_view name) {
  for (std::size_t i = 0; i < kFineNames.size(); ++i) {
    if (kFineNames[i] == name) return static_cast<FineClass>(i);
  }
  return std::nullopt;
}

FineClass fineClassFromId(int id) {
  if (id < 0 || id >= kNumFineClasses) {
    throw Error("fineClassFromId(...) : class id " + std::to_string(id) + " outside [0, 23]");
  }
  return static_cast<FineClass>(id);
}

SmgmClass toSmgm(FineClass c) {
  switch (c) {
    case FineClass::kCar:
      return SmgmClass::kCar;
    case FineClass::kTruck:
    case FineClass::kBus:
    case FineClass::kOtherVehicle:
    case FineClass::kMotorcyclist:
    case FineClass::kMotorcycle:
      return SmgmClass::kOtherVehicle;
    case FineClass::kBicyclist:
    case FineClass::kBicycle:
      return SmgmClass::kBicyclist;
    case FineClass::kPedestrian:
      return SmgmClass::kPedestrian;
    case FineClass::kSign:
    case FineClass::kTrafficLight:
    case FineClass::kPole:
    case FineClass::kConstructionCone:
      return SmgmClass::kTrafficObject;
    case FineClass::kBuilding:
      return SmgmClass::kBuilding;
    case FineClass::kVegetation:
    case FineClass::kTreeTrunk:
      return SmgmClass::kVegetation;
    case FineClass::kRoad:
    case FineClass::kLaneMarker:
      return SmgmClass::kRoad;
    case FineClass::kCurb:
    case FineClass::kSidewalk:
    case FineClass::kWalkable:
    case FineClass::kOtherGround:
      return SmgmClass::kUndrivable;
    case FineClass::kEgo:
      return SmgmClass::kEgo;
    case FineClass::kUndefined:
      return SmgmClass::kOthers;
  }
  return SmgmClass::kOthers;
}

std::string_view smgmClassName(SmgmClass c) {
  const auto i = static_cast<std::size_t>(c);
  return i < kSmgmNames.size() ? kSmgmNames[i] : "others";
}

bool isGround(FineClass c) {
  return c == FineClass::kRoad || c == FineClass::kLaneMarker || c == FineClass::kSidewalk ||
         c == FineClass::kWalkable || c == FineClass::kOtherGround;
}

int numClasses(LabelVariant v) {
  switch (v) {
    case LabelVariant::kFull:
      return kNumSmgmClasses;
    case LabelVariant::kFour:
      return 5;
    case LabelVariant::kSix:
      return 7;
    case LabelVariant::kBinary:
      return 3;
  }
  return kNumSmgmClasses;
}

std::uint8_t remap(std::uint8_t id, LabelVariant v) {
  if (v == LabelVariant::kFull) return id < kNumSmgmClasses ? id : 11;
  if (id == 0) return 0;
  const auto c = static_cast<SmgmClass>(id);
  const bool vehicle = c == SmgmClass::kCar || c == SmgmClass::kOtherVehicle;
  switch (v) {
    case LabelVariant::kBinary:
      return vehicle ? 1 : 2;
    case LabelVariant::kFour:
      if (vehicle) return 1;
      if (c == SmgmClass::kBicyclist) return 2;
      if (c == SmgmClass::kPedestrian) return 3;
      return 4;
    case LabelVariant::kSix:
      if (vehicle) return 1;
      if (c == SmgmClass::kBicyclist) return 2;
      if (c == SmgmClass::kPedestrian) return 3;
      if (c == SmgmClass::kBuilding) return 4;
      if (c == SmgmClass::kRoad) return 5;
      return 6;
    case LabelVariant::kFull:
      break;
  }
  return id;
}

std::array<std::uint8_t, 256> remapTable(LabelVariant v) {
  std::array<std::uint8_t, 256> t{};
  for (int i = 0; i < 256; ++i) t[static_cast<std::size_t>(i)] = remap(static_cast<std::uint8_t>(i), v);
  return t;
}

std::string_view variantName(LabelVariant v) {
  switch (v) {
    case LabelVariant::kFull:
      return "full";
    case LabelVariant::kFour:
      return "4-label";
    case LabelVariant::kSix:
      return "6-label";
    case LabelVariant::kBinary:
      return "binary";
  }
  return "full";
}

std::string_view variantClassName(LabelVariant v, int id) {
  if (id < 0 || id >= numClasses(v))
    throw Error("variantClassName(" + std::string(variantName(v)) + ", " + std::to_string(id) + "): id outside [0, " +
                std::to_string(numClasses(v)) + ")");
  if (v == LabelVariant::kFull) return smgmClassName(static_cast<SmgmClass>(id));
  static constexpr std::string_view kFour[] = {"unobserved", "vehicle", "cyclist", "pedestrian", "others"};
  static constexpr std::string_view kSix[] = {"unobserved", "vehicle", "cyclist", "pedestrian",
                                              "building",   "road",    "others"};
  static constexpr std::string_view kBinary[] = {"unobserved", "vehicle", "others"};
  if (v == LabelVariant::kFour) return kFour[id];
  if (v == LabelVariant::kSix) return kSix[id];
  return kBinary[id];
}

LabelVariant variantFromName(std::string_view name) {
  for (auto v : {LabelVariant::kFull, LabelVariant::kFour, LabelVariant::kSix, LabelVariant::kBinary}) {
    if (variantName(v) == name) return v;
  }
  throw Error("variantFromName(...) : unknown label variant '" + std::string(name) +
              "' (expected full, 4-label, 6-label or binary)");
}

std::vector<std::uint8_t> latestObservedLabels(const std::uint8_t* smgm, int frames, std::size_t cells) {
  if (!smgm) throw core::Error("latestObservedLabels: null SMGM");
  std::vector<std::uint8_t> out(cells, 0);
  for (int t = 0; t < frames; ++t) {
    const std::uint8_t* s = smgm + static_cast<std::size_t>(t) * cells;
    for (std::size_t i = 0; i < cells; ++i)
      if (s[i] != 0) out[i] = s[i];
  }
  return out;
}

}  // namespace ogm::core
