// The leg actuators' torque-speed limits, one actuator per canonical joint
// (abad, hip, knee; the same on every leg).
//
// An electric joint: a permanent-magnet motor behind a gearbox, fed from a
// battery through a current-controlled drive (the MIT ActuatorModel's
// physics). For a joint torque command tau at joint speed qdot, gear ratio
// N, torque constant K_t, resistance R, supply voltage V and motor torque
// limit tau_m,max:
//   current i = tau / (N 1.5 K_t), back-EMF e = 2 K_t N qdot,
//   drive voltage v = clip(i R + e, -V, V),
//   delivered torque = N clip(1.5 K_t (v - e) / R, +-tau_m,max).
//
// A hydraulic joint (no motor model): a torque limit T and a speed limit S
// only. The full torque holds up to kHydraulicFullTorqueSpeedFraction of S
// and falls linearly to none at S (beyond it, the joint brakes), the same
// two clips in torque units, with D = T / ((1 - fraction) S):
//   delivered torque = clip(clip(tau + D qdot, +-D S) - D qdot, +-T).
#pragma once

#include <array>

#include "cheetah3/types.hpp"

namespace cheetah3 {

// the part of a hydraulic joint's speed limit up to which its full torque
// holds (a valve-controlled actuator's torque falls as T (1 - (qdot / S)^2);
// the linear fall from half the speed limit stays within T / 4 of it)
constexpr double kHydraulicFullTorqueSpeedFraction = 0.5;

// cheetah3.robot.actuator_model.core_model fills these from an
// ActuatorConfig, field by field (NaN in the fields a joint's kind does not use).
struct JointActuatorParameters {
  bool electric = true;             // false: hydraulic (torque_limit and speed_limit only)
  double gear_ratio = 1.0;          // N (electric)
  double motor_torque_limit = 0.0;  // N m at the motor (electric)
  double torque_constant = 0.0;     // N m / A (electric)
  double resistance = 0.0;          // ohm (electric)
  double voltage = 0.0;             // V (electric)
  double torque_limit = 0.0;        // N m at the joint (hydraulic)
  double speed_limit = 0.0;         // rad/s (hydraulic)
};

struct ActuatorParameters {
  std::array<JointActuatorParameters, 3> joints{};  // abad, hip, knee (repeated for every leg)
  bool enabled = true;                              // false: torques pass through unchanged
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
};

}  // namespace cheetah3
