#include "cheetah3/actuator_model.hpp"

#include <algorithm>

namespace cheetah3 {
namespace {

double Clip(double value, double bound) { return std::min(std::max(value, -bound), bound); }

// An electric joint's delivered torque (see the header).
double ElectricTorque(const JointActuatorParameters& joint, double commanded, double joint_velocity) {
  const double gear = joint.gear_ratio;
  const double kt = joint.torque_constant;
  const double resistance = joint.resistance;
  const double current = commanded / (gear * 1.5 * kt);
  const double back_emf = 2.0 * kt * gear * joint_velocity;
  const double voltage = Clip(current * resistance + back_emf, joint.voltage);
  const double motor_torque = 1.5 * kt * (voltage - back_emf) / resistance;
  return gear * Clip(motor_torque, joint.motor_torque_limit);
}

// A hydraulic joint's delivered torque (see the header).
double HydraulicTorque(const JointActuatorParameters& joint, double commanded, double joint_velocity) {
  const double damping = joint.torque_limit / ((1.0 - kHydraulicFullTorqueSpeedFraction) * joint.speed_limit);
  const double drive = Clip(commanded + damping * joint_velocity, damping * joint.speed_limit);
  return Clip(drive - damping * joint_velocity, joint.torque_limit);
}

}  // namespace

ActuatorModel::ActuatorModel(const ActuatorParameters& parameters) : parameters_(parameters) {}

JointVector ActuatorModel::DeliveredTorques(const JointVector& commanded, const JointVector& joint_velocities) const {
  if (!parameters_.enabled) {
    return commanded;
  }
  JointVector delivered;
  for (int j = 0; j < kNumJoints; ++j) {
    const JointActuatorParameters& joint = parameters_.joints[static_cast<std::size_t>(j % 3)];
    delivered[j] = joint.electric ? ElectricTorque(joint, commanded[j], joint_velocities[j])
                                  : HydraulicTorque(joint, commanded[j], joint_velocities[j]);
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
