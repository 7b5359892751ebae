// The condensed QP of eq. 29-30 under the friction pyramid of eq. 22-24,
// solved exactly in the core: minimise 1/2 U^T H U + g^T U (H symmetric
// positive definite) subject to, for each force triple (u_x, u_y, u_z),
// f_min <= u_z <= f_max, |u_x| <= mu u_z and |u_y| <= mu u_z.
//
// The method is Goldfarb and Idnani's dual active-set method (Math.
// Programming 27, 1983; MIT's MPC solves the QP with qpOASES, an active-set
// method too): it starts from the unconstrained minimiser -H^-1 g (the
// InteriorMinimizer's), and while a constraint is violated it adds the most
// violated one, raising its multiplier until the constraint holds; an active
// constraint whose multiplier would turn negative on the way is dropped. The
// multipliers of the active set stay non-negative and the stationarity
// condition H U + g = C_A^T u holds at every step, so that when no
// constraint is violated the KKT conditions hold: U is the QP's unique
// solution. The linear algebra is in the range space: one Cholesky
// factorisation of H, H^-1 c for each constraint added (two triangular
// solves), and the small Schur complement C_A H^-1 C_A^T of the active set.
#pragma once

#include <Eigen/Core>

namespace cheetah3 {

struct PyramidQpResult {
  bool solved = false;  // false: H not positive definite, a non-finite input, or no convergence
  int active = 0;       // constraints active at the solution (0: the unconstrained minimiser)
  int iterations = 0;   // constraints added and dropped
};

// Solves the QP above into U (its size that of g; H is n x n, n a multiple
// of 3). The pyramid is never empty for 0 <= f_min <= f_max, mu >= 0.
PyramidQpResult SolvePyramidQp(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                               double mu, double f_min, double f_max, Eigen::Ref<Eigen::VectorXd> U);

}  // namespace cheetah3
