#include "predictor/grid/semantic_grid.hpp"

namespace ogm::grid {

int smgmTier(std::uint8_t id) {
  switch (static_cast<core::SmgmClass>(id)) {
    case core::SmgmClass::kUnobserved:
      return 0;
    case core::SmgmClass::kEgo:
      return 4;
    case core::SmgmClass::kCar:
    case core::SmgmClass::kOtherVehicle:
    case core::SmgmClass::kBicyclist:
    case core::SmgmClass::kPedestrian:
      return 3;
    case core::SmgmClass::kRoad:
    case core::SmgmClass::kUndrivable:
      return 1;
    default:
      return 2;  // traffic object, building, vegetation, others
  }
}

namespace {
// smgmTier() for ids 0 .. kNumSmgmClasses - 1, as a table (resolveCell runs per cell).
constexpr std::array<int, core::kNumSmgmClasses> kTier = {0, 3, 3, 3, 3, 2, 2, 2, 1, 1, 4, 2};
}  // namespace

std::uint8_t resolveCell(const std::uint32_t* counts) {
  std::uint8_t best = 0;
  int best_tier = 0;
  std::uint32_t best_count = 0;
  for (int id = 1; id < core::kNumSmgmClasses; ++id) {
    const std::uint32_t n = counts[id];
    if (n == 0) continue;
    const int t = kTier[static_cast<std::size_t>(id)];
    if (t > best_tier || (t == best_tier && n > best_count)) {
      best = static_cast<std::uint8_t>(id);
      best_tier = t;
      best_count = n;
    }
  }
  return best;
}

const std::array<std::uint8_t, 65536>& smgmLookup() {
  static const std::array<std::uint8_t, 65536> lut = [] {
    std::array<std::uint8_t, 65536> t{};
    for (std::size_t i = 0; i < t.size(); ++i) {
      t[i] = i < static_cast<std::size_t>(core::kNumFineClasses)
                 ? static_cast<std::uint8_t>(core::toSmgm(static_cast<core::FineClass>(i)))
                 : static_cast<std::uint8_t>(core::SmgmClass::kOthers);
    }
    return t;
  }();
  return lut;
}

std::vector<std::uint8_t> pointSmgmIds(const core::LabeledCloud& cloud) {
  const auto& lut = smgmLookup();
  std::vector<std::uint8_t> ids(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) ids[i] = lut[cloud.label[i]];
  return ids;
}

}  // namespace ogm::grid
