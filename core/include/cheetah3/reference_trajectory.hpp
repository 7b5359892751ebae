// The MPC's reference trajectory of Sec. IV-B (cheetah3/mpc/reference_trajectory.py
// holds the heading law it is given and the reasons for each choice): the
// single-rigid-body states of steps 1..k, non-zero in the xy velocity, the
// xy position (integrated from the measured position), the height, the yaw
// (from the measured one at the commanded yaw rate plus a correction) and
// the yaw rate; on sloped ground the pitch follows part of the ground's
// slope along the yaw.
#pragma once

#include <Eigen/Core>

#include "cheetah3/signal_layouts.hpp"
#include "cheetah3/types.hpp"

namespace cheetah3 {

// What the reference is made from besides the measured state.
struct ReferenceCommand {
  double vx;           // forward, along the body as it faces (m/s)
  double vy;           // to the left (m/s)
  double yaw_rate;     // commanded (rad/s)
  double body_height;  // of the body origin above the ground (m)
};

struct ReferenceGround {
  double height;             // z of the ground the height is measured from (m)
  double com_height_offset;  // z of the centre of mass above the body origin (m)
  double slope_x;            // dz/dx of the ground (world)
  double slope_y;            // dz/dy of the ground (world)
  double pitch_with_slope;   // how much of the slope along the yaw the pitch follows
};

using ReferenceRows = Eigen::Matrix<double, Eigen::Dynamic, srb_state::kSize, Eigen::RowMajor>;

// The (k, 13) reference of steps 1..k of step dt from the measured 13-state
// x0: the yaw turns from x0's at yaw_rate + yaw_rate_correction (omega_z's
// reference the same); the velocity is the command's along the body as it
// faces (x0's yaw turned at the commanded rate alone), the positions its
// exact integral over each step; the gravity state is x0's.
void ReferenceTrajectory(const Eigen::Ref<const SrbStateVector>& x0, const ReferenceCommand& command, double dt,
                         const ReferenceGround& ground, double yaw_rate_correction,
                         Eigen::Ref<ReferenceRows> reference);

}  // namespace cheetah3
