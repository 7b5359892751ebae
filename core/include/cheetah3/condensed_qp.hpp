// The condensed QP of the paper (Sec. IV-D, eq. 27-32) for the
// single-rigid-body model of eq. 16-17, from the model's structure: with
// X = A_qp x0 + B_qp U, the cost 1/2 U^T H U + U^T g has H = 2 (B_qp^T L
// B_qp + K) (eq. 31) and g = 2 B_qp^T L (A_qp x0 - x_ref) (eq. 32), over the
// force variables of the feet in stance only (the swing feet's are
// eliminated).
//
// A force u on foot f, held through step j, changes the state of step
// i >= j (lag d = i - j) by: angular velocity dt M u, velocity dt / m u,
// orientation dt^2 (d + 1/2) Rz(psi)^T M u and position dt^2 (d + 1/2) / m u,
// with M = I_world,j^-1 [r_jf]x (eq. 15-16) and psi the yaw of A_c. The
// orientation and position rows (the lever) and the velocity rows (the hold)
// are disjoint, so each entry of H is a sum over the steps of two products
// of per-column constants: O(c^2 k) work, nothing formed of B_qp. L weighs
// the position, angular and linear velocity in the heading frame of psi
// (cheetah3.mpc.single_rigid_body.heading_frame), where the orientation's
// Euler angles already lie: a roll-rate weight weighs the roll rate
// whichever way the robot faces, not the world x rate.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "cheetah3/types.hpp"

namespace cheetah3 {

constexpr int kSrbStateSize = 13;

struct CondensedQpProblem {
  int horizon;                  // k
  const double* x0;             // (13) the present state, the last entry -g
  const double* reference;      // (k, 13) reference states of steps 1..k
  const double* yaws;           // (k) reference yaw of each step (for I_world)
  double state_yaw;             // the yaw of A_c (the reference's average, Sec. IV-C)
  const double* feet;           // (k, 4, 3) r from the CoM to each foot per step (m)
  const std::int64_t* columns;  // the force variables kept (3 per foot per step, step-major)
  int num_columns;
  double mass;                   // kg
  Matrix3 inertia_body_inverse;  // kg^-1 m^-2, body axes
  double dt;                     // s
  const double* state_weights;   // (13) the diagonal of L per step, heading frame (0 for the gravity state)
  double force_weight;           // alpha of K = alpha I, in the scaled variables
  double force_scale;            // N per unit of the decision variables
};

// H (c x c) and g (c) of the problem, in the variables u = f / force_scale.
void CondensedCost(const CondensedQpProblem& problem, Eigen::Ref<Eigen::MatrixXd> H, Eigen::Ref<Eigen::VectorXd> g);

}  // namespace cheetah3
