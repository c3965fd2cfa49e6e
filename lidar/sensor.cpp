#include "lidar/sensor.hpp"

#include <cmath>

#include "core/pose.hpp"

namespace ogm::lidar {

Sensor::Sensor(core::SensorConfig cfg) : cfg_(std::move(cfg)) {
  core::validateSensorConfig(cfg_);
  for (double e : core::beamElevationsDeg(cfg_)) elev_.push_back(e * core::kPi / 180.0);
  for (double e : elev_) {
    cos_e_.push_back(static_cast<float>(std::cos(e)));
    sin_e_.push_back(static_cast<float>(std::sin(e)));
  }
  for (int c = 0; c < cfg_.columns; ++c) {
    cos_a_.push_back(static_cast<float>(std::cos(azimuth(c))));
    sin_a_.push_back(static_cast<float>(std::sin(azimuth(c))));
  }
  mount_ = core::mountTransform(cfg_.mount);
}

double Sensor::azimuth(int column) const { return core::kPi - (column + 0.5) * 2.0 * core::kPi / cfg_.columns; }

double Sensor::columnTimeOffset(int column) const { return -period() + column * period() / cfg_.columns; }

Eigen::Vector3d Sensor::direction(int ring, int column) const {
  const double e = elevation(ring), a = azimuth(column);
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

}  // namespace ogm::lidar
