#include "cheetah3/reference_trajectory.hpp"

#include <cmath>

namespace cheetah3 {

void ReferenceTrajectory(const Eigen::Ref<const SrbStateVector>& x0, const ReferenceCommand& command, double dt,
                         const ReferenceGround& ground, double yaw_rate_correction,
                         Eigen::Ref<ReferenceRows> reference) {
  constexpr int kPitch = srb_state::kOrientation.start + 1;
  constexpr int kYaw = srb_state::kOrientation.start + 2;
  constexpr int kX = srb_state::kComPosition.start;
  constexpr int kHeight = srb_state::kComPosition.start + 2;
  constexpr int kYawRate = srb_state::kAngularVelocity.start + 2;
  constexpr int kVx = srb_state::kLinearVelocity.start;
  constexpr int kGravity = srb_state::kGravity.start;
  reference.setZero();
  const double height = ground.height + command.body_height + ground.com_height_offset;
  // the displacement's running sum, added to x0's position at each step (as
  // the Python law's cumulative sum is: the same value to the bit)
  double dx = 0.0;
  double dy = 0.0;
  for (Eigen::Index i = 0; i < reference.rows(); ++i) {
    const double steps = static_cast<double>(i + 1);
    // the body faces the measured yaw turned at the commanded rate; the
    // reference's yaw adds the correction
    const double facing = x0(kYaw) + command.yaw_rate * dt * steps;
    const double yaw = facing + yaw_rate_correction * dt * steps;
    const double cos_facing = std::cos(facing);
    const double sin_facing = std::sin(facing);
    const double world_vx = cos_facing * command.vx - sin_facing * command.vy;
    const double world_vy = sin_facing * command.vx + cos_facing * command.vy;
    dx += world_vx * dt;
    dy += world_vy * dt;
    auto row = reference.row(i);
    row(kYaw) = yaw;
    // nose up (negative pitch) where the ground rises ahead
    const double rise = ground.slope_x * std::cos(yaw) + ground.slope_y * std::sin(yaw);
    row(kPitch) = -ground.pitch_with_slope * std::atan(rise);
    row(kX) = x0(kX) + dx;
    row(kX + 1) = x0(kX + 1) + dy;
    row(kHeight) = height;
    row(kYawRate) = command.yaw_rate + yaw_rate_correction;
    row(kVx) = world_vx;
    row(kVx + 1) = world_vy;
    row(kGravity) = x0(kGravity);
  }
}

}  // namespace cheetah3
