#include "cheetah3/footstep_placement.hpp"

#include <algorithm>
#include <cmath>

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

}  // namespace cheetah3
