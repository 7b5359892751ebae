#include "cheetah3/condensed_qp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

namespace cheetah3 {
namespace {

using SrbVector = Eigen::Matrix<double, kSrbStateSize, 1>;
using ColumnSrbMatrix = Eigen::Matrix<double, kSrbStateSize, kSrbStateSize>;

constexpr int kOrientation = srb_state::kOrientation.start;
constexpr int kPosition = srb_state::kComPosition.start;
constexpr int kAngularVelocity = srb_state::kAngularVelocity.start;
constexpr int kLinearVelocity = srb_state::kLinearVelocity.start;
constexpr int kGravity = srb_state::kGravity.start;
constexpr int kRoll = kOrientation;
constexpr int kPitch = kOrientation + 1;
constexpr int kYaw = kOrientation + 2;

// A_c(psi) of eq. 16-17: Theta_dot = Rz(psi)^T omega, p_dot = pdot, pddot_z
// driven by the gravity state.
template <typename Matrix>
void FillContinuousStateMatrix(double yaw, Matrix& A) {
  A.setZero();
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  A(kRoll, kAngularVelocity) = c;
  A(kRoll, kAngularVelocity + 1) = s;
  A(kPitch, kAngularVelocity) = -s;
  A(kPitch, kAngularVelocity + 1) = c;
  A(kYaw, kAngularVelocity + 2) = 1.0;
  A.template block<3, 3>(kPosition, kLinearVelocity).setIdentity();
  A(kLinearVelocity + 2, kGravity) = 1.0;
}

ColumnSrbMatrix ContinuousStateMatrix(double yaw) {
  ColumnSrbMatrix A;
  FillContinuousStateMatrix(yaw, A);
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
  const ColumnSrbMatrix A = ContinuousStateMatrix(p.state_yaw);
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
    for (const int block : {kPosition, kAngularVelocity, kLinearVelocity}) {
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
    const Vector3 angular = yaw_rotation * (p.InertiaBodyInverse(step) * (yaw_rotation.transpose() * arm));
    // Theta_dot = Rz(psi)^T omega, and the heading frame's p, omega, pdot
    response.col(column).head<3>() = heading_transpose * angular;
    response.col(column).tail<3>() = heading_transpose.col(axis) / p.mass;
  }
  response *= p.force_scale;
  // the orientation and position rows (the lever), the angular and linear
  // velocity rows (the hold)
  static_assert(kPosition == kOrientation + 3 && kLinearVelocity == kAngularVelocity + 3 &&
                kAngularVelocity == kPosition + 3);
  const Eigen::Matrix<double, 6, 1> lever_weights = weights.segment<6>(kOrientation);
  const Eigen::Matrix<double, 6, 1> hold_weights = weights.segment<6>(kAngularVelocity);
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
      gradient += dt2 * (i - ja + 0.5) * weighted_lever.col(a).dot(e.segment<6>(kOrientation)) +
                  p.dt * weighted_hold.col(a).dot(e.segment<6>(kAngularVelocity));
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

void ContinuousModel(double state_yaw, double yaw, const double* feet, double mass, const Matrix3& inertia_body_inverse,
                     SrbMatrix& A, SrbInputMatrix& B) {
  FillContinuousStateMatrix(state_yaw, A);
  const Matrix3 yaw_rotation = RotationZ(yaw);
  const Matrix3 inertia_world_inverse = yaw_rotation * inertia_body_inverse * yaw_rotation.transpose();
  B.setZero();
  for (int foot = 0; foot < kNumLegs; ++foot) {
    const Eigen::Map<const Vector3> r(feet + 3 * foot);
    Matrix3 skew;
    skew << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
    B.block<3, 3>(kAngularVelocity, 3 * foot) = inertia_world_inverse * skew;
    B.block<3, 3>(kLinearVelocity, 3 * foot) = Matrix3::Identity() / mass;
  }
}

void DiscreteModel(double state_yaw, double yaw, const double* feet, double mass, const Matrix3& inertia_body_inverse,
                   double dt, SrbMatrix& A, SrbInputMatrix& B) {
  SrbMatrix A_c;
  SrbInputMatrix B_c;
  ContinuousModel(state_yaw, yaw, feet, mass, inertia_body_inverse, A_c, B_c);
  A = SrbMatrix::Identity() + A_c * dt + (A_c * A_c) * (0.5 * dt * dt);
  B = B_c * dt + (A_c * B_c) * (0.5 * dt * dt);
}

void CondensedPrediction(const CondensedQpProblem& p, Eigen::Ref<RowMatrix> A_qp, Eigen::Ref<RowMatrix> B_qp) {
  const int k = p.horizon;
  // A_d^j = exp(A_c j dt) = I + A_c j dt + A_c^2 (j dt)^2 / 2 (A_c^3 = 0)
  SrbMatrix A_c;
  FillContinuousStateMatrix(p.state_yaw, A_c);
  const SrbMatrix A_c2 = A_c * A_c;
  std::vector<SrbMatrix, Eigen::aligned_allocator<SrbMatrix>> powers(static_cast<size_t>(k + 1));
  for (int j = 0; j <= k; ++j) {
    const double elapsed = p.dt * j;
    powers[static_cast<size_t>(j)] = SrbMatrix::Identity() + A_c * elapsed + A_c2 * (0.5 * elapsed * elapsed);
  }
  for (int i = 0; i < k; ++i) {
    A_qp.middleRows<kSrbStateSize>(kSrbStateSize * i) = powers[static_cast<size_t>(i + 1)];
  }
  B_qp.setZero();
  SrbMatrix A_d;
  SrbInputMatrix B_d;
  int cached_step = -1;
  for (int column = 0; column < p.num_columns; ++column) {
    const std::int64_t index = p.columns[column];
    const int step = static_cast<int>(index / (3 * kNumLegs));
    if (step != cached_step) {
      DiscreteModel(p.state_yaw, p.yaws[step], p.feet + 3 * kNumLegs * step, p.mass, p.InertiaBodyInverse(step), p.dt,
                    A_d, B_d);
      cached_step = step;
    }
    const SrbVector b = B_d.col(static_cast<int>(index % (3 * kNumLegs))) * p.force_scale;
    for (int i = step; i < k; ++i) {
      B_qp.block<kSrbStateSize, 1>(kSrbStateSize * i, column) = powers[static_cast<size_t>(i - step)] * b;
    }
  }
}

void CondensedGradientMaps(const CondensedQpProblem& p, Eigen::Ref<RowMatrix> G_x, Eigen::Ref<RowMatrix> G_ref) {
  const int k = p.horizon;
  RowMatrix A_qp(kSrbStateSize * k, kSrbStateSize);
  RowMatrix B_qp(kSrbStateSize * k, p.num_columns);
  CondensedPrediction(p, A_qp, B_qp);
  // g = 2 B_qp^T T^T L T (A_qp x0 - x_ref), T turning each step's state into
  // the heading frame of psi (position, angular and linear velocity)
  SrbMatrix frame = SrbMatrix::Identity();
  const Matrix3 heading_transpose = RotationZ(p.state_yaw).transpose();
  for (const int block : {kPosition, kAngularVelocity, kLinearVelocity}) {
    frame.block<3, 3>(block, block) = heading_transpose;
  }
  const Eigen::Map<const SrbVector> weights(p.state_weights);
  const SrbMatrix weighed = frame.transpose() * weights.asDiagonal() * frame;
  for (int i = 0; i < k; ++i) {
    G_ref.middleCols<kSrbStateSize>(kSrbStateSize * i) =
        -2.0 * B_qp.middleRows<kSrbStateSize>(kSrbStateSize * i).transpose() * weighed;
  }
  G_x = -G_ref * A_qp;
}

bool InteriorMinimizer(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                       double mu, double f_min, double f_max, Eigen::Ref<Eigen::VectorXd> U) {
  const Eigen::LLT<Eigen::MatrixXd> cholesky(H);
  if (cholesky.info() != Eigen::Success) {
    return false;
  }
  U = -cholesky.solve(g);
  for (Eigen::Index force = 0; force + 2 < U.size(); force += 3) {
    const double fx = U[force];
    const double fy = U[force + 1];
    const double fz = U[force + 2];
    // written so that a NaN fails every test
    if (!(fz >= f_min && fz <= f_max && std::abs(fx) <= mu * fz && std::abs(fy) <= mu * fz)) {
      return false;
    }
  }
  return true;
}

}  // namespace cheetah3
