#pragma once
// Semantic classes: the fine classes of the Waymo Open Dataset v1.4 segmentation set
// (plus ego, id 23), and the label map to the 12 SMGM ids of the paper (DESIGN.md).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ogm::core {

/// Fine class of a LiDAR point (Waymo v1.4 `Type` enumeration; 23 = ego, this project).
enum class FineClass : std::uint16_t {
  kUndefined = 0,
  kCar = 1,
  kTruck = 2,
  kBus = 3,
  kOtherVehicle = 4,
  kMotorcyclist = 5,
  kBicyclist = 6,
  kPedestrian = 7,
  kSign = 8,
  kTrafficLight = 9,
  kPole = 10,
  kConstructionCone = 11,
  kBicycle = 12,
  kMotorcycle = 13,
  kBuilding = 14,
  kVegetation = 15,
  kTreeTrunk = 16,
  kCurb = 17,
  kRoad = 18,
  kLaneMarker = 19,
  kOtherGround = 20,
  kWalkable = 21,
  kSidewalk = 22,
  kEgo = 23,
};
inline constexpr int kNumFineClasses = 24;

/// SMGM class ids (DESIGN.md "Semantic classes"); 0 = no point in the cell.
enum class SmgmClass : std::uint8_t {
  kUnobserved = 0,
  kCar = 1,
  kOtherVehicle = 2,
  kBicyclist = 3,
  kPedestrian = 4,
  kTrafficObject = 5,
  kBuilding = 6,
  kVegetation = 7,
  kRoad = 8,
  kUndrivable = 9,
  kEgo = 10,
  kOthers = 11,
};
inline constexpr int kNumSmgmClasses = 12;

/// The paper's SMGM variants, applied as remaps when training (never in datasets).
enum class LabelVariant { kFull, kFour, kSix, kBinary };

/// Fine class name in snake case ("car", "traffic_light", "ego").
std::string_view fineClassName(FineClass c);
/// Inverse of fineClassName; std::nullopt for an unknown name.
std::optional<FineClass> fineClassFromName(std::string_view name);
/// Fine class from a raw id; throws core::Error for an id outside [0, 23].
FineClass fineClassFromId(int id);

/// The label map: fine class -> SMGM id.
SmgmClass toSmgm(FineClass c);
std::string_view smgmClassName(SmgmClass c);

/// Ground classes for ground-removal evaluation: road, lane marker, sidewalk,
/// walkable, other ground. Curbs are neither (see docs/GRID.md).
bool isGround(FineClass c);

/// Number of one-hot channels of a variant (id 0 included): 12, 5, 7, 3.
int numClasses(LabelVariant v);
/// Remap a 12-class SMGM id into a variant's id space. 0 stays 0, ego -> others.
///  kFour:   1 vehicle (car, other vehicle), 2 cyclist, 3 pedestrian, 4 others
///  kSix:    kFour's + 4 building, 5 road, 6 others
///  kBinary: 1 vehicle, 2 others
std::uint8_t remap(std::uint8_t smgm_id, LabelVariant v);
/// 256-entry lookup table for remap (fast path for whole grids).
std::array<std::uint8_t, 256> remapTable(LabelVariant v);
std::string_view variantName(LabelVariant v);
/// Name of id `id` in a variant's space ("vehicle", "cyclist", ...; the SMGM class names
/// for kFull); throws core::Error for an id outside [0, numClasses(v)).
std::string_view variantClassName(LabelVariant v, int id);
/// "full"|"4-label"|"6-label"|"binary"; throws core::Error naming the value otherwise.
LabelVariant variantFromName(std::string_view name);

/// Per cell the id of the latest of `frames` SMGM frames [frames, H, W] that observed it
/// (id != kUnobserved, in any label variant); 0 where none did (also for frames = 0).
std::vector<std::uint8_t> latestObservedLabels(const std::uint8_t* smgm, int frames, std::size_t cells);

}  // namespace ogm::core
