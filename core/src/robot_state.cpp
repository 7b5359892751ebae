#include "cheetah3/robot_state.hpp"

#include <cmath>

namespace cheetah3 {

Matrix3 RotationFromQuaternion(const Vector4& quaternion_wxyz) {
  const double norm = std::sqrt(quaternion_wxyz.squaredNorm());
  const double w = quaternion_wxyz[0] / norm;
  const double x = quaternion_wxyz[1] / norm;
  const double y = quaternion_wxyz[2] / norm;
  const double z = quaternion_wxyz[3] / norm;
  Matrix3 rotation;
  rotation << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),          //
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return rotation;
}

Matrix3 Skew(const Vector3& v) {
  Matrix3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

RobotState::RobotState(const RobotStateVector& x)
    : rotation(RotationFromQuaternion(x.segment<4>(robot_state::kQuaternion.start))),
      position(x.segment<3>(robot_state::kPosition.start)),
      joint_positions(x.segment<kNumJoints>(robot_state::kJointPositions.start)),
      angular_velocity(x.segment<3>(robot_state::kAngularVelocity.start)),
      linear_velocity(x.segment<3>(robot_state::kLinearVelocity.start)),
      joint_velocities(x.segment<kNumJoints>(robot_state::kJointVelocities.start)) {}

Vector3 RobotState::GravityInBody(double gravity) const { return -gravity * rotation.row(2).transpose(); }

}  // namespace cheetah3
