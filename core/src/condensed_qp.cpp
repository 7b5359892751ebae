#include "cheetah3/condensed_qp.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace cheetah3 {
namespace {

using SrbVector = Eigen::Matrix<double, kSrbStateSize, 1>;
using SrbMatrix = Eigen::Matrix<double, kSrbStateSize, kSrbStateSize>;

// A_c(psi) of eq. 16-17: Theta_dot = Rz(psi)^T omega, p_dot = pdot, pddot_z
// driven by the gravity state.
SrbMatrix ContinuousStateMatrix(double yaw) {
  SrbMatrix A = SrbMatrix::Zero();
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  A(0, 6) = c;
  A(0, 7) = s;
  A(1, 6) = -s;
  A(1, 7) = c;
  A(2, 8) = 1.0;
  A.block<3, 3>(3, 9).setIdentity();
  A(11, 12) = 1.0;
  return A;
}

Matrix3 RotationZ(double yaw) {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  Matrix3 R;
  R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return R;
}

}  // namespace

void CondensedCost(const CondensedQpProblem& p, Eigen::Ref<Eigen::MatrixXd> H, Eigen::Ref<Eigen::VectorXd> g) {
  const int k = p.horizon;
  const int c = p.num_columns;
  const Eigen::Map<const SrbVector> x0(p.x0);
  const Eigen::Map<const SrbVector> weights(p.state_weights);
  // the unforced error A_qp x0 - x_ref of each step, in closed form
  // (A_d^j = exp(A_c j dt) = I + A_c j dt + A_c^2 (j dt)^2 / 2, A_c^3 = 0)
  const SrbMatrix A = ContinuousStateMatrix(p.state_yaw);
  const SrbVector drift = A * x0;
  const SrbVector curvature = A * drift;
  // L weighs the position and the angular and linear velocities in the
  // heading frame of psi (the world turned by the yaw of A_c), so that the
  // cost is the same whichever way the robot faces
  const Matrix3 heading_transpose = RotationZ(p.state_yaw).transpose();
  std::vector<SrbVector, Eigen::aligned_allocator<SrbVector>> error(static_cast<size_t>(k));
  for (int i = 0; i < k; ++i) {
    const double elapsed = p.dt * (i + 1);
    SrbVector& e = error[static_cast<size_t>(i)];
    e = x0 + elapsed * drift + (0.5 * elapsed * elapsed) * curvature -
        Eigen::Map<const SrbVector>(p.reference + kSrbStateSize * i);
    for (int block = 3; block < 12; block += 3) {
      e.segment<3>(block) = heading_transpose * e.segment<3>(block);
    }
  }
  // per column: its step, and the response of the heading-frame state to a
  // unit force: its angular and linear acceleration, which the orientation
  // and position rows see through the lever (the lag of each step) and the
  // angular and linear velocity rows hold directly
  std::vector<int> steps(static_cast<size_t>(c));
  Eigen::Matrix<double, 6, Eigen::Dynamic> response(6, c);
  for (int column = 0; column < c; ++column) {
    const std::int64_t index = p.columns[column];
    const int step = static_cast<int>(index / (3 * kNumLegs));
    const int foot = static_cast<int>((index % (3 * kNumLegs)) / 3);
    const int axis = static_cast<int>(index % 3);
    steps[static_cast<size_t>(column)] = step;
    const Eigen::Map<const Vector3> r(p.feet + 3 * (kNumLegs * step + foot));
    const Vector3 arm = r.cross(Vector3::Unit(axis));  // [r]x e_axis
    const Matrix3 yaw_rotation = RotationZ(p.yaws[step]);
    const Vector3 angular = yaw_rotation * (p.inertia_body_inverse * (yaw_rotation.transpose() * arm));
    // Theta_dot = Rz(psi)^T omega, and the heading frame's p, omega, pdot
    response.col(column).head<3>() = heading_transpose * angular;
    response.col(column).tail<3>() = heading_transpose.col(axis) / p.mass;
  }
  response *= p.force_scale;
  const Eigen::Matrix<double, 6, 1> lever_weights = weights.head<6>();
  const Eigen::Matrix<double, 6, 1> hold_weights = weights.segment<6>(6);
  const Eigen::Matrix<double, 6, Eigen::Dynamic> weighted_lever = lever_weights.asDiagonal() * response;
  const Eigen::Matrix<double, 6, Eigen::Dynamic> weighted_hold = hold_weights.asDiagonal() * response;
  // (c, c) products over the 6 rows, coefficient by coefficient (a blocked GEMM of
  // inner size 6 took 10 times as long beyond 200 columns)
  const Eigen::MatrixXd lever_products = response.transpose().lazyProduct(weighted_lever);
  const Eigen::MatrixXd hold_products = response.transpose().lazyProduct(weighted_hold);
  const double dt2 = p.dt * p.dt;
  // sum over the steps both forces act on of their levers' lags
  Eigen::MatrixXd lag_products = Eigen::MatrixXd::Zero(k, k);
  for (int ja = 0; ja < k; ++ja) {
    for (int jb = ja; jb < k; ++jb) {
      double sum = 0.0;
      for (int i = jb; i < k; ++i) {
        sum += (i - ja + 0.5) * (i - jb + 0.5);
      }
      lag_products(ja, jb) = lag_products(jb, ja) = sum;
    }
  }
  for (int a = 0; a < c; ++a) {
    const int ja = steps[static_cast<size_t>(a)];
    double gradient = 0.0;
    for (int i = ja; i < k; ++i) {
      const SrbVector& e = error[static_cast<size_t>(i)];
      gradient += dt2 * (i - ja + 0.5) * weighted_lever.col(a).dot(e.head<6>()) +
                  p.dt * weighted_hold.col(a).dot(e.segment<6>(6));
    }
    g[a] = 2.0 * gradient;
    for (int b = a; b < c; ++b) {
      const int jb = steps[static_cast<size_t>(b)];
      const int first = std::max(ja, jb);
      const double value =
          dt2 * dt2 * lag_products(ja, jb) * lever_products(a, b) + dt2 * (k - first) * hold_products(a, b);
      H(a, b) = 2.0 * value;
      H(b, a) = 2.0 * value;
    }
    H(a, a) += 2.0 * p.force_weight;
  }
}

}  // namespace cheetah3
