// The robot-state vector every controller system reads (RobotStateVector of
// cheetah3/signal_layouts.hpp), and the rotations derived from it.
#pragma once

#include "cheetah3/signal_layouts.hpp"
#include "cheetah3/types.hpp"

namespace cheetah3 {

// The body-to-world rotation of a (w, x, y, z) quaternion, normalised first.
Matrix3 RotationFromQuaternion(const Vector4& quaternion_wxyz);

// [v]x, with [v]x u = v x u.
Matrix3 Skew(const Vector3& v);

// The robot-state vector unpacked.
struct RobotState {
  Matrix3 rotation;
  Vector3 position;
  JointVector joint_positions;
  Vector3 angular_velocity;
  Vector3 linear_velocity;
  JointVector joint_velocities;

  explicit RobotState(const RobotStateVector& x);

  // Gravity acceleration (0, 0, -g) in body coordinates.
  Vector3 GravityInBody(double gravity) const;
};

}  // namespace cheetah3
