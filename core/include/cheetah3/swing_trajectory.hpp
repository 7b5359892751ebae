// The swing-foot trajectory. In x and y the foot moves from lift-off to
// touchdown on a trapezoidal speed profile within the first
// `horizontal_fraction` of the swing: its speed ramps up at a constant
// acceleration over the first `ramp_fraction` of that time, holds, and ramps
// down over the last `ramp_fraction`. In z two cubic blends 3 s^2 - 2 s^3
// take it up to the apex at mid-swing and down to the target. Zero velocity
// at both ends: the foot lands at rest on the ground, and with a horizontal
// fraction under 1 it comes down over its foothold instead of striking the
// ground still moving forward when it lags its height (a 3 m/s gallop, hips
// at their speed limit, bounced feet off the ground that way and missed
// whole stances).
//
// For a travel D in a time T the peak speed is D / ((1 - r) T) and the peak
// acceleration D / (r (1 - r) T^2): with r = 0.25, 1.33 D / T and
// 5.3 D / T^2, against 1.5 D / T and 6 D / T^2 for a cubic blend. The peak
// speed is what the hips must reach in a fast gallop: with 30 rad/s legs at
// 5 m/s (and 45 rad/s swing gains) they peaked at 29-30 rad/s on the cubic
// blend and 21 rad/s on the trapezoid (r = 0.25).
#pragma once

#include "cheetah3/types.hpp"

namespace cheetah3 {

struct SwingReference {
  Vector3 position;      // m, world
  Vector3 velocity;      // m/s
  Vector3 acceleration;  // m/s^2
};

// One foot's reference at `phase` in [0, 1] of a swing of `duration` s from
// `start` to `target`, with its apex `height` above the higher end point;
// `horizontal_fraction` in (0, 1], `ramp_fraction` in (0, 0.5].
SwingReference SwingTrajectory(const Vector3& start, const Vector3& target, double height, double phase,
                               double duration, double horizontal_fraction, double ramp_fraction);

// A world reference as the body sees it (the swing law's, eq. 1-3): relative
// to the body's origin `body_position` (m, world), in its axes `rotation`
// (body to world), the body moving at `body_velocity` (m/s) and turning at
// `angular_velocity` (rad/s), both world. With r the reference relative to
// the body (world axes): r_b = R^T r, r_b' = R^T (r' - omega x r) and
// r_b'' = R^T (r'' - 2 omega x r' + omega x (omega x r)), the Coriolis and
// centripetal accelerations of the turning axes. Without them a 6 m/s
// gallop's swing feet, moving at up to 12 m/s past a body pitching at
// 4 rad/s, trailed their height by 2.5-3 cm from mid-swing and struck the
// ground before touchdown (docs/controller.md). The body's own linear and
// angular accelerations (in r'' and a term - omega' x r) are not in the
// robot state: the feedback takes them.
SwingReference InBodyFrame(const SwingReference& world, const Vector3& body_position, const Matrix3& rotation,
                           const Vector3& body_velocity, const Vector3& angular_velocity);

}  // namespace cheetah3
