#include <gtest/gtest.h>

#include "core/pose.hpp"

using namespace ogm::core;

TEST(Pose2, SumoAngleConversion) {
  EXPECT_NEAR(yawFromSumoAngle(0.0), kPi / 2, 1e-12);          // north
  EXPECT_NEAR(yawFromSumoAngle(90.0), 0.0, 1e-12);             // east
  EXPECT_NEAR(yawFromSumoAngle(180.0), -kPi / 2, 1e-12);       // south
  EXPECT_NEAR(std::abs(yawFromSumoAngle(270.0)), kPi, 1e-12);  // west
  for (double a : {0.0, 12.5, 90.0, 181.0, 359.0}) EXPECT_NEAR(sumoAngleFromYaw(yawFromSumoAngle(a)), a, 1e-9);
}

TEST(Pose2, CompositionAndInverse) {
  const Pose2 a{1.0, 2.0, kPi / 2};
  const Pose2 b{3.0, 0.0, 0.0};
  const Pose2 ab = a.compose(b);  // 3 m ahead of a, which faces north
  EXPECT_NEAR(ab.x, 1.0, 1e-12);
  EXPECT_NEAR(ab.y, 5.0, 1e-12);
  EXPECT_NEAR(ab.yaw, kPi / 2, 1e-12);
  const Pose2 id = a.compose(a.inverse());
  EXPECT_NEAR(id.x, 0.0, 1e-12);
  EXPECT_NEAR(id.y, 0.0, 1e-12);
  EXPECT_NEAR(id.yaw, 0.0, 1e-12);
  const Pose2 rel = a.between(ab);
  EXPECT_NEAR(rel.x, 3.0, 1e-12);
  EXPECT_NEAR(rel.y, 0.0, 1e-12);
  const Eigen::Vector2d p{0.5, -1.5};
  const Eigen::Vector2d q = a.inverseTransform(a.transform(p));
  EXPECT_NEAR((p - q).norm(), 0.0, 1e-12);
}

TEST(Pose2, WrapAngle) {
  EXPECT_NEAR(wrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(-kPi / 2 - 2 * kPi), -kPi / 2, 1e-12);
}
