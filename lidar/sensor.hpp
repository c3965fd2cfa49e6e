#pragma once
// The beam model of a spinning LiDAR: ring elevations, column azimuths and firing times,
// the mount pose. Pure geometry over core::SensorConfig (validated on construction).
//
// Conventions (docs/LIDAR.md): ring 0 is the top beam; the head spins clockwise seen
// from above (like Velodyne/Waymo units) and column 0 points backwards, so column c has
// azimuth pi - (c + 0.5) 2 pi / C in the sensor frame (x forward, y left) and fires at
// time offset -0.1 s + c 0.1 s / C relative to the frame time (the sweep of frame t
// covers [t - 100 ms, t)).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "core/config/sensor.hpp"

namespace ogm::lidar {

class Sensor {
 public:
  /// Throws core::Error (validateSensorConfig) for an unusable configuration.
  explicit Sensor(core::SensorConfig cfg);

  const core::SensorConfig& config() const { return cfg_; }
  int beams() const { return static_cast<int>(elev_.size()); }
  int columns() const { return cfg_.columns; }
  int rays() const { return beams() * columns(); }
  /// Rotation period [s] (0.1 s).
  double period() const { return 1.0 / cfg_.rotation_hz; }

  double elevation(int ring) const { return elev_[static_cast<std::size_t>(ring)]; }  ///< [rad]
  double azimuth(int column) const;                                                   ///< [rad], sensor frame
  double columnTimeOffset(int column) const;                                          ///< [s], in [-0.1, 0)
  /// Unit ray direction of (ring, column) in the sensor frame.
  Eigen::Vector3d direction(int ring, int column) const;
  /// Sensor -> ego transform (mount pose).
  const Eigen::Isometry3d& mount() const { return mount_; }

  // Tables for the ray caster (float, per ring / per column).
  const std::vector<float>& cosElevation() const { return cos_e_; }
  const std::vector<float>& sinElevation() const { return sin_e_; }
  const std::vector<float>& cosAzimuth() const { return cos_a_; }
  const std::vector<float>& sinAzimuth() const { return sin_a_; }

 private:
  core::SensorConfig cfg_;
  std::vector<double> elev_;
  std::vector<float> cos_e_, sin_e_, cos_a_, sin_a_;
  Eigen::Isometry3d mount_ = Eigen::Isometry3d::Identity();
};

}  // namespace ogm::lidar
