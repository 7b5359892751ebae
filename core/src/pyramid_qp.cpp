#include "cheetah3/pyramid_qp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace cheetah3 {
namespace {

constexpr int kRowsPerForce = 6;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// One row c^T U >= b of a force triple's pyramid: u_z >= f_min,
// -u_z >= -f_max, mu u_z - u_x >= 0, mu u_z + u_x >= 0, mu u_z - u_y >= 0,
// mu u_z + u_y >= 0 (rows 0 to 5 of the triple).
struct PyramidRow {
  Eigen::Index lateral;  // of u_x or u_y in U; -1 for the bounds on u_z
  double lateral_coefficient;
  Eigen::Index normal;  // of u_z in U
  double normal_coefficient;
  double bound;

  double Times(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    const double along_normal = normal_coefficient * x[normal];
    return lateral < 0 ? along_normal : along_normal + lateral_coefficient * x[lateral];
  }
};

PyramidRow Row(int constraint, double mu, double f_min, double f_max) {
  const Eigen::Index force = 3 * (constraint / kRowsPerForce);
  switch (constraint % kRowsPerForce) {
    case 0:
      return {-1, 0.0, force + 2, 1.0, f_min};
    case 1:
      return {-1, 0.0, force + 2, -1.0, -f_max};
    case 2:
      return {force, -1.0, force + 2, mu, 0.0};
    case 3:
      return {force, 1.0, force + 2, mu, 0.0};
    case 4:
      return {force + 1, -1.0, force + 2, mu, 0.0};
    default:
      return {force + 1, 1.0, force + 2, mu, 0.0};
  }
}

}  // namespace

PyramidQpResult SolvePyramidQp(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                               double mu, double f_min, double f_max, Eigen::Ref<Eigen::VectorXd> U) {
  PyramidQpResult result;
  const Eigen::Index n = g.size();
  if (n % 3 != 0 || H.rows() != n || H.cols() != n || U.size() != n || !(f_min <= f_max) || !(mu >= 0.0)) {
    return result;
  }
  const Eigen::LLT<Eigen::MatrixXd> cholesky(H);
  if (cholesky.info() != Eigen::Success) {
    return result;
  }
  U = -cholesky.solve(g);
  if (!U.allFinite()) {
    return result;
  }
  const int num_rows = static_cast<int>(kRowsPerForce * (n / 3));
  // a violation below this is none (the scaled forces are of order one)
  const double tolerance = 1e-9 * (1.0 + std::abs(f_max));
  const int max_iterations = 4 * num_rows + 10;

  // the active set: its rows, their multipliers, H^-1 c of each (columns of
  // V) and the Schur complement S = C_A H^-1 C_A^T; at most n rows (each
  // added one is independent of the others)
  std::vector<int> active;
  active.reserve(static_cast<size_t>(n));
  std::vector<char> is_active(static_cast<size_t>(num_rows), 0);
  Eigen::VectorXd multipliers(n);
  Eigen::MatrixXd V(n, n);
  Eigen::MatrixXd S(n, n);
  Eigen::LLT<Eigen::MatrixXd> schur;
  Eigen::VectorXd direction(n);  // H^-1 c_p of the row being added
  Eigen::VectorXd step(n);       // the primal direction z
  Eigen::VectorXd dual(n);       // the active multipliers' rates r
  Eigen::VectorXd row_vector = Eigen::VectorXd::Zero(n);
  int q = 0;
  const auto refactor = [&]() {
    schur.compute(S.topLeftCorner(q, q));
    return q == 0 || schur.info() == Eigen::Success;
  };

  for (;;) {
    // the most violated row
    int added = -1;
    double slack = -tolerance;
    for (int i = 0; i < num_rows; ++i) {
      if (is_active[static_cast<size_t>(i)]) {
        continue;
      }
      const PyramidRow row = Row(i, mu, f_min, f_max);
      const double row_slack = row.Times(U) - row.bound;
      if (row_slack < slack) {
        slack = row_slack;
        added = i;
      }
    }
    if (added < 0) {
      break;
    }
    const PyramidRow row = Row(added, mu, f_min, f_max);
    row_vector[row.normal] = row.normal_coefficient;
    if (row.lateral >= 0) {
      row_vector[row.lateral] = row.lateral_coefficient;
    }
    direction = cholesky.solve(row_vector);
    row_vector.setZero();
    const double row_curvature = row.Times(direction);  // c_p^T H^-1 c_p > 0
    double added_multiplier = 0.0;
    for (;;) {
      if (++result.iterations > max_iterations) {
        return result;
      }
      // raising the added row's multiplier by t moves U by t z and the
      // active multipliers by -t r, keeping the active rows active
      if (q > 0) {
        for (int j = 0; j < q; ++j) {
          dual[j] = Row(active[static_cast<size_t>(j)], mu, f_min, f_max).Times(direction);
        }
        dual.head(q) = schur.solve(dual.head(q));
        step = direction - V.leftCols(q) * dual.head(q);
      } else {
        step = direction;
      }
      const double curvature = row.Times(step);  // c_p^T z >= 0
      const double full = curvature > 1e-12 * row_curvature ? -slack / curvature : kInfinity;
      double partial = kInfinity;
      int dropped = -1;
      for (int j = 0; j < q; ++j) {
        if (dual[j] > 1e-12 && multipliers[j] / dual[j] < partial) {
          partial = multipliers[j] / dual[j];
          dropped = j;
        }
      }
      const double t = std::min(full, partial);
      if (!std::isfinite(t)) {
        return result;  // an empty pyramid: cannot happen for f_min <= f_max
      }
      multipliers.head(q) -= t * dual.head(q);
      added_multiplier += t;
      if (std::isfinite(full)) {
        U += t * step;
        slack += t * curvature;
      }
      if (full <= partial) {
        for (int j = 0; j < q; ++j) {
          S(j, q) = S(q, j) = Row(active[static_cast<size_t>(j)], mu, f_min, f_max).Times(direction);
        }
        S(q, q) = row_curvature;
        V.col(q) = direction;
        multipliers[q] = added_multiplier;
        active.push_back(added);
        is_active[static_cast<size_t>(added)] = 1;
        ++q;
        if (!refactor()) {
          return result;
        }
        break;
      }
      // the dropped row leaves the active set; the added row's step goes on
      is_active[static_cast<size_t>(active[static_cast<size_t>(dropped)])] = 0;
      active.erase(active.begin() + dropped);
      for (int j = dropped; j + 1 < q; ++j) {
        V.col(j) = V.col(j + 1);
        multipliers[j] = multipliers[j + 1];
        S.row(j).head(q) = S.row(j + 1).head(q);
      }
      for (int j = dropped; j + 1 < q; ++j) {
        S.col(j).head(q) = S.col(j + 1).head(q);
      }
      --q;
      if (!refactor()) {
        return result;
      }
    }
  }
  result.active = q;
  result.solved = U.allFinite();
  return result;
}

}  // namespace cheetah3
