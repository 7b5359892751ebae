#include "cheetah3/safety_limits.hpp"

#include <cmath>

namespace cheetah3 {

JointCommandVectors LimitJointCommands(const SafetyLimitValues& limits, const JointCommandVectors& desired,
                                       const JointVector& q, const JointVector& qd) {
  JointCommandVectors limited = desired;
  for (int j = 0; j < kNumJoints; ++j) {
    const double torque_limit = limits.torque[j];
    double velocity = std::fmin(std::fmax(desired.velocity[j], -limits.velocity[j]), limits.velocity[j]);
    double kp = std::fmax(desired.kp[j], 0.0);
    double kd = std::fmax(desired.kd[j], 0.0);
    // the torque the motor's PD adds at the last measured state
    const double pd = kp * (desired.position[j] - q[j]) + kd * (velocity - qd[j]);
    double torque = std::fmin(std::fmax(desired.torque[j] + pd, -torque_limit), torque_limit) - pd;
    double position = desired.position[j];
    const double lower = limits.position_lower[j] + limits.soft_stop_margin;
    const double upper = limits.position_upper[j] - limits.soft_stop_margin;
    if (q[j] < lower || q[j] > upper) {
      const double outward = q[j] > upper ? 1.0 : -1.0;
      const double push_back = limits.soft_stop_kp * ((q[j] < lower ? lower : upper) - q[j]);
      // a command that pushes the joint back inside harder stands
      if (outward * (torque + pd) > outward * push_back) {
        torque = std::fmin(std::fmax(push_back, -torque_limit), torque_limit);
        kp = 0.0;
        kd = limits.soft_stop_kd;
        velocity = 0.0;
        position = q[j];
      }
    }
    limited.position[j] = position;
    limited.velocity[j] = velocity;
    limited.kp[j] = kp;
    limited.kd[j] = kd;
    limited.torque[j] = torque;
  }
  return limited;
}

std::pair<double, double> RollPitchFromQuaternion(double w, double x, double y, double z) {
  const double squared_norm = w * w + x * x + y * y + z * z;
  const double sin_pitch = 2.0 * (w * y - x * z) / squared_norm;
  const double pitch = std::asin(std::fmin(1.0, std::fmax(-1.0, sin_pitch)));
  const double roll = std::atan2(2.0 * (w * x + y * z), w * w - x * x - y * y + z * z);
  return {roll, pitch};
}

std::pair<double, double> ImuRollPitch(const double* wxyz) {
  const double w = wxyz[0], x = wxyz[1], y = wxyz[2], z = wxyz[3];
  // the squared norm is NaN for a quaternion that is not finite, and fails the test
  if (!(w * w + x * x + y * y + z * z > 0.25) || !std::isfinite(w) || !std::isfinite(x) || !std::isfinite(y) ||
      !std::isfinite(z)) {
    return {0.0, 0.0};
  }
  return RollPitchFromQuaternion(w, x, y, z);
}

CommandFault FirstCommandFault(const JointVector& missed, double max_missed, double roll, double pitch, double max_tilt,
                               const JointVector& q, const JointVector& qd, const JointCommandVectors& desired) {
  if ((missed.array() >= max_missed).any()) {
    return CommandFault::kStaleMotor;
  }
  if (std::fmax(std::fabs(roll), std::fabs(pitch)) > max_tilt) {
    return CommandFault::kTilt;
  }
  if (!q.allFinite() || !qd.allFinite()) {
    return CommandFault::kNonFiniteMeasurement;
  }
  if (!desired.position.allFinite() || !desired.velocity.allFinite() || !desired.kp.allFinite() ||
      !desired.kd.allFinite() || !desired.torque.allFinite()) {
    return CommandFault::kNonFiniteCommand;
  }
  return CommandFault::kNone;
}

}  // namespace cheetah3
