#include "core/pose.hpp"

#include "core/config/sensor.hpp"

namespace ogm::core {

double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

double yawFromSumoAngle(double sumo_deg) { return wrapAngle((90.0 - sumo_deg) * kPi / 180.0); }

double sumoAngleFromYaw(double yaw) {
  double deg = 90.0 - yaw * 180.0 / kPi;
  deg = std::fmod(deg, 360.0);
  if (deg < 0.0) deg += 360.0;
  return deg;
}

Pose2 Pose2::compose(const Pose2& o) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {x + c * o.x - s * o.y, y + s * o.x + c * o.y, wrapAngle(yaw + o.yaw)};
}

Pose2 Pose2::inverse() const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {-(c * x + s * y), -(-s * x + c * y), wrapAngle(-yaw)};
}

Eigen::Vector2d Pose2::transform(const Eigen::Vector2d& p) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
}

Eigen::Vector2d Pose2::inverseTransform(const Eigen::Vector2d& p) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double dx = p.x() - x, dy = p.y() - y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

Eigen::Isometry3d mountTransform(const SensorMount& m) {
  const double d = kPi / 180.0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(m.yaw_deg * d, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(m.pitch_deg * d, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(m.roll_deg * d, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(m.x, m.y, m.z);
  return t;
}

}  // namespace ogm::core
