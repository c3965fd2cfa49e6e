#pragma once
// SE(2) poses in the world frame (SUMO network coordinates: x east, y north, metres)
// and SUMO's angle convention (degrees clockwise from north).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace ogm::core {

struct SensorMount;

inline constexpr double kPi = 3.14159265358979323846;

/// Wrap an angle to (-pi, pi] [rad].
double wrapAngle(double a);
/// SUMO angle [deg, clockwise from north] -> yaw [rad, counter-clockwise from east].
double yawFromSumoAngle(double sumo_deg);
/// Inverse of yawFromSumoAngle, result in [0, 360).
double sumoAngleFromYaw(double yaw);

/// Rigid 2-D transform: a point p in this pose's frame is R(yaw) p + (x, y) in the parent.
struct Pose2 {
  double x = 0.0;    ///< [m]
  double y = 0.0;    ///< [m]
  double yaw = 0.0;  ///< [rad], counter-clockwise from +x

  /// this ∘ other: `other` expressed in this frame, returned in the parent frame.
  Pose2 compose(const Pose2& other) const;
  Pose2 inverse() const;
  /// Map a point from this frame to the parent frame.
  Eigen::Vector2d transform(const Eigen::Vector2d& p) const;
  /// Map a point from the parent frame into this frame.
  Eigen::Vector2d inverseTransform(const Eigen::Vector2d& p) const;
  /// Pose of `other` (parent frame) relative to this one: inverse() ∘ other.
  Pose2 between(const Pose2& other) const { return inverse().compose(other); }
};

/// A sensor mount as an isometry (sensor -> ego): translation (x, y, z), R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Isometry3d mountTransform(const SensorMount& m);

}  // namespace ogm::core
