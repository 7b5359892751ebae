// Footstep placement: the heuristic of eq. 33, p_des = p_ref + v_CoM
// dt_stance / 2, where p_ref is the ground point beneath the hip at
// touchdown, plus the velocity-error correction k (v - v_cmd) of the MIT
// code. The hip at touchdown is predicted with the commanded velocity and
// yaw rate (the reference trajectory supplies future values, Sec. V).
#pragma once

#include <Eigen/Core>

#include "cheetah3/types.hpp"

namespace cheetah3 {

struct FootstepGains {
  double velocity_feedback_gain;  // k (s)
  double max_offset;              // the clamp on the velocity terms, per axis (m)
};

// The world-frame touchdown targets of the four feet (rows), at z =
// ground_height: each hip's ground point at its touchdown (the body moved
// at the commanded velocity, `command_velocity` in the heading frame of
// `yaw`, and turned at the commanded yaw rate until then), plus the hip's
// velocity (the measured body velocity's xy and the turn's omega x r) times
// half its stance, plus k times the velocity error, those two clamped to
// max_offset. hip_positions: body frame (m); time_to_touchdown,
// stance_durations: s per foot.
LegRows FootstepTargets(const Vector3& body_position, double yaw, const Vector3& body_velocity,
                        const Eigen::Vector2d& command_velocity, double command_yaw_rate, const LegRows& hip_positions,
                        const Vector4& time_to_touchdown, const Vector4& stance_durations, const FootstepGains& gains,
                        double ground_height);

}  // namespace cheetah3
