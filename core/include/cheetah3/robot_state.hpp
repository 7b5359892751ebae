// The robot-state vector every controller system reads (37 entries, laid out
// as Drake's floating-base state), and the rotations derived from it.
#pragma once

#include "cheetah3/types.hpp"

namespace cheetah3 {

// A named slice of a vector: [start, start + size).
struct Slice {
  int start;
  int size;
};

namespace robot_state {
constexpr int kSize = 37;
constexpr Slice kQuaternion{0, 4};         // (w, x, y, z), body to world
constexpr Slice kPosition{4, 3};           // body origin, world (m)
constexpr Slice kJointPositions{7, 12};    // canonical joint order (rad)
constexpr Slice kAngularVelocity{19, 3};   // world axes (rad/s)
constexpr Slice kLinearVelocity{22, 3};    // body origin, world (m/s)
constexpr Slice kJointVelocities{25, 12};  // canonical joint order (rad/s)
}  // namespace robot_state

using RobotStateVector = Eigen::Matrix<double, robot_state::kSize, 1>;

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
