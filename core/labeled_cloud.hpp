#pragma once
// A LiDAR sweep in the ego frame (x forward, y left, z up; origin on the ground under
// the ego's centre), one label per point. Structure of arrays for speed.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/labels.hpp"

namespace ogm::core {

struct LabeledPoint {
  float x = 0, y = 0, z = 0;   ///< ego frame [m]
  float intensity = 0;         ///< [0, 1]
  std::uint16_t label = 0;     ///< FineClass id
  std::uint32_t instance = 0;  ///< 0 = none, else an instance id (see lidar::World)
  std::uint16_t ring = 0;      ///< beam index, 0 = top beam
  std::uint16_t column = 0;    ///< azimuth column
  float range = 0;             ///< from the sensor origin [m]
  float time_offset = 0;       ///< relative to the frame time (<= 0) [s]
};

struct LabeledCloud {
  double timestamp = 0.0;  ///< frame time [s]
  std::vector<float> x, y, z, intensity, range, time_offset;
  std::vector<std::uint16_t> label, ring, column;
  std::vector<std::uint32_t> instance;

  std::size_t size() const { return x.size(); }
  bool empty() const { return x.empty(); }
  void clear();
  void reserve(std::size_t n);
  void push_back(const LabeledPoint& p);
  LabeledPoint at(std::size_t i) const;
  FineClass fineClass(std::size_t i) const { return static_cast<FineClass>(label[i]); }
};

}  // namespace ogm::core
