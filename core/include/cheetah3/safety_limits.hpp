// The safety supervisor's per-tick numbers (cheetah3.hardware.safety_supervisor):
// the limits it puts on every joint command it lets through, and its checks
// for a fault. Its state machine and its fault messages stay in Python.
#pragma once

#include <utility>

#include "cheetah3/types.hpp"

namespace cheetah3 {

struct SafetyLimitValues {
  JointVector torque;          // N m
  JointVector position_lower;  // rad
  JointVector position_upper;  // rad
  JointVector velocity;        // rad/s
  double soft_stop_margin;     // rad inside the position limits
  double soft_stop_kp;         // N m / rad pushing back past a soft stop
  double soft_stop_kd;         // N m s / rad
};

// What a motor is asked: position and velocity setpoints, PD gains and
// feed-forward torque, per joint (joint side, canonical order).
struct JointCommandVectors {
  JointVector position;
  JointVector velocity;
  JointVector kp;
  JointVector kd;
  JointVector torque;
};

// The command limited for joints measured at q, qd: velocity setpoints
// within their limits, gains not negative, the feed-forward capped so that
// with the motor's PD at the measured state the torque stays within its
// limit; a joint past a soft stop is pushed back (soft_stop_kp towards the
// stop, soft_stop_kd damping, within the torque limit) unless its command
// already pushes it back harder. Each joint's limit depends on that joint alone.
JointCommandVectors LimitJointCommands(const SafetyLimitValues& limits, const JointCommandVectors& desired,
                                       const JointVector& q, const JointVector& qd);

// The first fault of a running supervisor's checks, in their order.
enum class CommandFault {
  kNone = 0,
  kStaleMotor = 1,            // a motor missed max_missed exchanges in a row
  kTilt = 2,                  // |roll| or |pitch| beyond max_tilt
  kNonFiniteMeasurement = 3,  // a measured position or velocity
  kNonFiniteCommand = 4,      // a field of the controller's command
};

// The roll and pitch (rad) of eq. 8 (Z-Y-X) of a (w, x, y, z) quaternion,
// normalised first.
std::pair<double, double> RollPitchFromQuaternion(double w, double x, double y, double z);

// The body's roll and pitch as the supervisor checks them, from an IMU
// sample's orientation (w, x, y, z): (0, 0) for one that is no rotation
// (not finite, or of squared norm 0.25 or less: no sample yet).
std::pair<double, double> ImuRollPitch(const double* wxyz);

CommandFault FirstCommandFault(const JointVector& missed, double max_missed, double roll, double pitch, double max_tilt,
                               const JointVector& q, const JointVector& qd, const JointCommandVectors& desired);

}  // namespace cheetah3
