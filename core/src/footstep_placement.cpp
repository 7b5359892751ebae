#include "cheetah3/footstep_placement.hpp"

#include <algorithm>
#include <cmath>

#include "cheetah3/gait_schedule.hpp"

namespace cheetah3 {

LegRows FootstepTargets(const Vector3& body_position, double yaw, const Vector3& body_velocity,
                        const Eigen::Vector2d& command_velocity, double command_yaw_rate, const LegRows& hip_positions,
                        const Vector4& time_to_touchdown, const Vector4& stance_durations, const FootstepGains& gains,
                        double ground_height) {
  const double cos_yaw = std::cos(yaw);
  const double sin_yaw = std::sin(yaw);
  const double command_x = cos_yaw * command_velocity.x() - sin_yaw * command_velocity.y();
  const double command_y = sin_yaw * command_velocity.x() + cos_yaw * command_velocity.y();
  const double max_offset = gains.max_offset;
  LegRows targets;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double t = time_to_touchdown(leg);
    const double yaw_touchdown = yaw + command_yaw_rate * t;
    const double cos_td = std::cos(yaw_touchdown);
    const double sin_td = std::sin(yaw_touchdown);
    const double hip_x = hip_positions(leg, 0);
    const double hip_y = hip_positions(leg, 1);
    const double offset_x = cos_td * hip_x - sin_td * hip_y;  // the hip from the body origin, world axes
    const double offset_y = sin_td * hip_x + cos_td * hip_y;
    // the hip's own velocity while the body turns: v + omega x r
    const double hip_velocity_x = body_velocity.x() + command_yaw_rate * -offset_y;
    const double hip_velocity_y = body_velocity.y() + command_yaw_rate * offset_x;
    const double half_stance = stance_durations(leg) / 2;
    const double k = gains.velocity_feedback_gain;
    const double correction_x = hip_velocity_x * half_stance + k * (body_velocity.x() - command_x);
    const double correction_y = hip_velocity_y * half_stance + k * (body_velocity.y() - command_y);
    targets(leg, 0) = body_position.x() + t * command_x + offset_x + std::clamp(correction_x, -max_offset, max_offset);
    targets(leg, 1) = body_position.y() + t * command_y + offset_y + std::clamp(correction_y, -max_offset, max_offset);
    targets(leg, 2) = ground_height;
  }
  return targets;
}

void FootholdsOfInstant(const FootholdPlanner& planner, const Eigen::Ref<const RobotStateVector>& robot,
                        const Eigen::Ref<const OperatorCommandVector>& command,
                        const Eigen::Ref<const GaitTimingVector>& timing, const Eigen::Ref<const LegStateVector>& legs,
                        double t, LegRows& footholds) {
  const double period = timing(gait_timing::kPeriod.start);
  const Vector4 duty_factors = timing.segment<4>(gait_timing::kDutyFactors.start);
  const GaitTiming gait{period, timing.segment<4>(gait_timing::kOffsets.start), duty_factors};
  const GaitLegState schedule = GaitLegStateAt(gait, t - timing(gait_timing::kCycleStart.start));
  LegRows hips = planner.hips;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    hips(leg, 0) += timing(gait_timing::kFootholdOffsets.start + 2 * leg);
    hips(leg, 1) += timing(gait_timing::kFootholdOffsets.start + 2 * leg + 1);
  }
  const int q = robot_state::kQuaternion.start;
  const double w = robot(q), x = robot(q + 1), y = robot(q + 2), z = robot(q + 3);
  const double yaw = std::atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z);
  const Eigen::Vector2d command_velocity(command(operator_command::kVx.start), command(operator_command::kVy.start));
  footholds = FootstepTargets(robot.segment<3>(robot_state::kPosition.start), yaw,
                              robot.segment<3>(robot_state::kLinearVelocity.start), command_velocity,
                              command(operator_command::kYawRate.start), hips, schedule.time_to_touchdown,
                              duty_factors * period, planner.gains, 0.0);
  const int plane = leg_state::kGroundPlane.start;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double ground = legs(plane) + legs(plane + 1) * footholds(leg, 0) + legs(plane + 2) * footholds(leg, 1);
    footholds(leg, 2) = ground + planner.foot_height;
  }
}

}  // namespace cheetah3
