#include "cheetah3/stance_leg_law.hpp"

namespace cheetah3 {

Vector3 StanceLegTorques(const LegState& legs, int leg, const Matrix3& rotation, const Vector3& force_world,
                         const Vector3& planted_velocity, double foot_damping) {
  const Matrix3& jacobian = legs.jacobians[static_cast<size_t>(leg)];
  Vector3 torques =
      legs.coriolis_gravity.row(leg).transpose() - jacobian.transpose() * (rotation.transpose() * force_world);
  if (foot_damping > 0) {
    torques += foot_damping * (jacobian.transpose() * (planted_velocity - legs.foot_velocities.row(leg).transpose()));
  }
  return torques;
}

}  // namespace cheetah3
