#include "cheetah3/swing_leg_law.hpp"

namespace cheetah3 {

Vector3 SwingLegTorques(const LegState& legs, int leg, const Vector3& position_reference,
                        const Vector3& velocity_reference, const Vector3& acceleration_reference,
                        const SwingConfig& swing) {
  const size_t l = static_cast<size_t>(leg);
  const Matrix3& lambda = legs.operational_space_inertias[l];
  const Vector3 apparent_mass = lambda.diagonal();
  const Vector3& omega = swing.natural_frequency;
  const Vector3 kp = omega.cwiseProduct(omega).cwiseProduct(apparent_mass);
  const Vector3 kd = (2.0 * swing.damping_ratio * omega).cwiseProduct(apparent_mass);
  const Vector3 feedback = kp.cwiseProduct(position_reference - legs.foot_positions.row(leg).transpose()) +
                           kd.cwiseProduct(velocity_reference - legs.foot_velocities.row(leg).transpose());
  const Vector3 desired = lambda * (acceleration_reference - legs.bias_accelerations.row(leg).transpose());
  return legs.jacobians[l].transpose() * (feedback + desired) + legs.coriolis_gravity.row(leg).transpose();
}

}  // namespace cheetah3
