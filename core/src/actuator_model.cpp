#include "cheetah3/actuator_model.hpp"

#include <algorithm>

namespace cheetah3 {

ActuatorModel::ActuatorModel(const ActuatorParameters& parameters) : parameters_(parameters) {
  for (int leg = 0; leg < kNumLegs; ++leg) {
    gear_.segment<3>(3 * leg) = parameters.gear_ratios;
  }
}

JointVector ActuatorModel::DeliveredTorques(const JointVector& commanded, const JointVector& joint_velocities) const {
  if (!parameters_.enabled) {
    return commanded;
  }
  const double kt = parameters_.torque_constant;
  const double resistance = parameters_.resistance;
  const double supply = parameters_.voltage;
  const double limit = parameters_.motor_torque_limit;
  JointVector delivered;
  for (int j = 0; j < kNumJoints; ++j) {
    const double gear = gear_[j];
    const double current = commanded[j] / (gear * 1.5 * kt);
    const double back_emf = 2.0 * kt * gear * joint_velocities[j];
    const double voltage = std::min(std::max(current * resistance + back_emf, -supply), supply);
    const double motor_torque = 1.5 * kt * (voltage - back_emf) / resistance;
    delivered[j] = gear * std::min(std::max(motor_torque, -limit), limit);
  }
  return delivered;
}

void ActuatorModel::TorqueLimits(const JointVector& joint_velocities, const JointVector& effort_limits,
                                 JointVector& lower, JointVector& upper) const {
  if (!parameters_.enabled) {
    lower = -effort_limits;
    upper = effort_limits;
    return;
  }
  const JointVector saturating = 1e3 * effort_limits;
  upper = DeliveredTorques(saturating, joint_velocities).cwiseMin(effort_limits);
  lower = DeliveredTorques(-saturating, joint_velocities).cwiseMax(-effort_limits);
}

}  // namespace cheetah3
