// Footstep placement: the heuristic of eq. 33, p_des = p_ref + v_CoM
// dt_stance / 2, where p_ref is the ground point beneath the hip at
// touchdown, plus the velocity-error correction k (v - v_cmd) of the MIT
// code. The hip at touchdown is predicted with the commanded velocity and
// yaw rate (the reference trajectory supplies future values, Sec. V).
#pragma once

#include <Eigen/Core>

#include "cheetah3/signal_layouts.hpp"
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

// FootstepPlanner's (cheetah3/controller/footstep_planner.py) fixed
// parameters.
struct FootholdPlanner {
  LegRows hips;         // nominal hip positions, body frame (m), at the stance width
  FootstepGains gains;  // of eq. 33's velocity terms
  double foot_height;   // of the foot-sphere centre above the ground plane (m)
};

// The footholds of an instant, FootstepPlanner's output (rows: each foot's
// next touchdown, world frame, the foot-sphere centre): FootstepTargets of
// the robot state (its yaw straight from its quaternion, eq. 8's Z-Y-X), the
// command, and the gait timing at time t (each leg's time to touchdown; its
// stance, duty factor times period), the hips moved by the gait's foothold
// offsets; each put on the leg state's ground plane z = a + b x + c y,
// foot_height above it.
void FootholdsOfInstant(const FootholdPlanner& planner, const Eigen::Ref<const RobotStateVector>& robot,
                        const Eigen::Ref<const OperatorCommandVector>& command,
                        const Eigen::Ref<const GaitTimingVector>& timing, const Eigen::Ref<const LegStateVector>& legs,
                        double t, LegRows& footholds);

}  // namespace cheetah3
