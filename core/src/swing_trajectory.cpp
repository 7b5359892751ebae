#include "cheetah3/swing_trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace cheetah3 {
namespace {

struct Profile {
  double value;
  double rate;
  double curvature;
};

// b(s) = 3 s^2 - 2 s^3 and its first two derivatives.
Profile CubicBlend(double s) { return {3 * s * s - 2 * std::pow(s, 3), 6 * s * (1 - s), 6 - 12 * s}; }

// Travel from 0 to 1 on a trapezoidal speed profile ramping over [0, r] and
// [1 - r, 1]: the cruise line peak (s - r / 2) less what the two parabolic
// ramps take off it.
Profile Trapezoid(double s, double r) {
  const double peak = 1.0 / (1.0 - r);
  const double early = std::max(r - s, 0.0) / r;
  const double late = std::max(s - (1.0 - r), 0.0) / r;
  return {peak * (s - r / 2 + r * (early * early - late * late) / 2), peak * (1.0 - early - late),
          peak / r * ((early > 0 ? 1.0 : 0.0) - (late > 0 ? 1.0 : 0.0))};
}

}  // namespace

SwingReference SwingTrajectory(const Vector3& start, const Vector3& target, double height, double phase,
                               double duration, double horizontal_fraction, double ramp_fraction) {
  phase = std::min(std::max(phase, 0.0), 1.0);
  duration = std::max(duration, 1e-6);
  const bool moving = phase < horizontal_fraction;
  Profile horizontal = Trapezoid(std::min(phase / horizontal_fraction, 1.0), ramp_fraction);
  horizontal.rate = moving ? horizontal.rate / horizontal_fraction : 0.0;
  horizontal.curvature = moving ? horizontal.curvature / (horizontal_fraction * horizontal_fraction) : 0.0;
  const Vector3 delta = target - start;
  SwingReference reference;
  reference.position = start + delta * horizontal.value;
  reference.velocity = delta * (horizontal.rate / duration);
  reference.acceleration = delta * (horizontal.curvature / (duration * duration));

  const double apex = std::max(start.z(), target.z()) + height;
  const bool rising = phase < 0.5;
  const Profile vertical = CubicBlend(rising ? 2 * phase : 2 * phase - 1);
  const double z_from = rising ? start.z() : apex;
  const double z_to = rising ? apex : target.z();
  reference.position.z() = z_from + (z_to - z_from) * vertical.value;
  reference.velocity.z() = (z_to - z_from) * vertical.rate * 2 / duration;
  reference.acceleration.z() = (z_to - z_from) * vertical.curvature * 4 / (duration * duration);
  return reference;
}

SwingReference InBodyFrame(const SwingReference& world, const Vector3& body_position, const Matrix3& rotation,
                           const Vector3& body_velocity, const Vector3& angular_velocity) {
  const Vector3& omega = angular_velocity;
  const Vector3 relative = world.position - body_position;
  const Vector3 relative_velocity = world.velocity - body_velocity;
  return {rotation.transpose() * relative, rotation.transpose() * (relative_velocity - omega.cross(relative)),
          rotation.transpose() *
              (world.acceleration - 2.0 * omega.cross(relative_velocity) + omega.cross(omega.cross(relative)))};
}

}  // namespace cheetah3
