// The leg actuators' torque-speed limits: a permanent-magnet motor behind a
// gearbox, fed from a battery through a current-controlled drive (the MIT
// ActuatorModel's physics). For a joint torque command tau at joint speed
// qdot, gear ratio N, torque constant K_t, resistance R, supply voltage V
// and motor torque limit tau_m,max:
//   current i = tau / (N 1.5 K_t), back-EMF e = 2 K_t N qdot,
//   drive voltage v = clip(i R + e, -V, V),
//   delivered torque = N clip(1.5 K_t (v - e) / R, +-tau_m,max).
#pragma once

#include "cheetah3/types.hpp"

namespace cheetah3 {

struct ActuatorParameters {
  Vector3 gear_ratios;        // abad, hip, knee (repeated for every leg)
  double motor_torque_limit;  // N m at the motor
  double torque_constant;     // N m / A
  double resistance;          // ohm
  double voltage;             // V
  bool enabled;               // false: torques pass through unchanged
};

class ActuatorModel {
 public:
  explicit ActuatorModel(const ActuatorParameters& parameters);

  // The joint torques (N m) the actuators deliver for `commanded` at the
  // joint speeds `joint_velocities` (rad/s), canonical order.
  JointVector DeliveredTorques(const JointVector& commanded, const JointVector& joint_velocities) const;

  // The most negative and most positive torques they can deliver at these
  // speeds, also within `effort_limits`.
  void TorqueLimits(const JointVector& joint_velocities, const JointVector& effort_limits, JointVector& lower,
                    JointVector& upper) const;

  const ActuatorParameters& parameters() const { return parameters_; }

 private:
  ActuatorParameters parameters_;
  JointVector gear_;
};

}  // namespace cheetah3
