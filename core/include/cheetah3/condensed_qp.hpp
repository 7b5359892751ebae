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

#include "cheetah3/signal_layouts.hpp"
#include "cheetah3/types.hpp"

namespace cheetah3 {

// the single-rigid-body state of eq. 17 (SrbStateVector of cheetah3/signals/layouts.py)
constexpr int kSrbStateSize = srb_state::kSize;
using SrbMatrix = Eigen::Matrix<double, kSrbStateSize, kSrbStateSize, Eigen::RowMajor>;
using SrbInputMatrix = Eigen::Matrix<double, kSrbStateSize, 3 * kNumLegs, Eigen::RowMajor>;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct CondensedQpProblem {
  int horizon;                  // k
  const double* x0;             // (13) the present state, the last entry -g
  const double* reference;      // (k, 13) reference states of steps 1..k
  const double* yaws;           // (k) reference yaw of each step (for I_world)
  double state_yaw;             // the yaw of A_c (the reference's average, Sec. IV-C)
  const double* feet;           // (k, 4, 3) r from the CoM to each foot per step (m)
  const std::int64_t* columns;  // the force variables kept (3 per foot per step, step-major)
  int num_columns;
  double mass;                          // kg
  const double* inertia_body_inverses;  // (k, 3, 3) row-major, or one (3, 3) for every step (kg^-1 m^-2, body axes)
  int inertia_stride;                   // 9: one inverse inertia per step; 0: the same at every step
  double dt;                            // s
  const double* state_weights;          // (13) the diagonal of L per step, heading frame (0 for the gravity state)
  double force_weight;                  // alpha of K = alpha I, in the scaled variables
  double force_scale;                   // N per unit of the decision variables

  // the body's inverse inertia at `step` (the one the stance of that step meets)
  Matrix3 InertiaBodyInverse(int step) const {
    return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(inertia_body_inverses +
                                                                          inertia_stride * step);
  }
};

// H (c x c) and g (c) of the problem, in the variables u = f / force_scale.
void CondensedCost(const CondensedQpProblem& problem, Eigen::Ref<Eigen::MatrixXd> H, Eigen::Ref<Eigen::VectorXd> g);

// The model of eq. 16-17 at one step and its zero-order hold (eq. 25-26):
// A_c(state_yaw), B_c(r_1..r_4, yaw) with I_world^-1 = Rz I_B^-1 Rz^T (eq.
// 15), and A_d = I + A_c dt + A_c^2 dt^2 / 2, B_d = B_c dt + A_c B_c dt^2 / 2
// (exact: the extended matrix of eq. 25 cubes to zero). feet: (4, 3) r_i from
// the CoM, world (m).
void ContinuousModel(double state_yaw, double yaw, const double* feet, double mass, const Matrix3& inertia_body_inverse,
                     SrbMatrix& A, SrbInputMatrix& B);
void DiscreteModel(double state_yaw, double yaw, const double* feet, double mass, const Matrix3& inertia_body_inverse,
                   double dt, SrbMatrix& A, SrbInputMatrix& B);

// A_qp (13k x 13) and B_qp (13k x c) of eq. 27 over the problem's columns
// (B_qp in the variables u = f / force_scale): X = A_qp x0 + B_qp U.
void CondensedPrediction(const CondensedQpProblem& problem, Eigen::Ref<RowMatrix> A_qp, Eigen::Ref<RowMatrix> B_qp);

// The maps of the gradient g of eq. 32, which is linear in the present state
// and the reference: g = G_x x0 + G_ref vec(reference), with G_x (c x 13) and
// G_ref (c x 13k); with H they give the law where no constraint is active,
// U = -H^-1 g.
void CondensedGradientMaps(const CondensedQpProblem& problem, Eigen::Ref<RowMatrix> G_x, Eigen::Ref<RowMatrix> G_ref);

// The minimiser U = -H^-1 g of the condensed cost (H positive definite,
// Cholesky) and whether it lies in the friction pyramid of eq. 22-24 (each
// force triple: |u_x|, |u_y| <= mu u_z, f_min <= u_z <= f_max, in the scaled
// units). When it does it is the QP's solution (no constraint active, the
// multipliers zero: the KKT conditions hold); false also when H is not
// positive definite.
bool InteriorMinimizer(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                       double mu, double f_min, double f_max, Eigen::Ref<Eigen::VectorXd> U);

}  // namespace cheetah3
