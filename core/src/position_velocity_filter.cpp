#include "cheetah3/position_velocity_filter.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace cheetah3 {

Vector4 ContactTrust(const Vector4& contact, const Vector4& phase, double window) {
  Vector4 trust;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double rising = std::min(phase[leg] / window, 1.0);
    const double falling = std::min((1.0 - phase[leg]) / window, 1.0);
    trust[leg] = contact[leg] > 0.5 ? std::min(rising, falling) : 0.0;
  }
  return trust;
}

Vector4 SlipTrust(const Vector4& trust, const LegRows& body_velocities, double slip_speed) {
  std::array<int, kNumLegs> trusted{};
  int count = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (trust[leg] > 0.5) {
      trusted[static_cast<size_t>(count++)] = leg;
    }
  }
  if (count < 2) {
    return trust;
  }
  // the median of the trusted rows, per axis
  Vector3 consensus;
  for (int axis = 0; axis < 3; ++axis) {
    std::array<double, kNumLegs> column{};
    for (int i = 0; i < count; ++i) {
      column[static_cast<size_t>(i)] = body_velocities(trusted[static_cast<size_t>(i)], axis);
    }
    std::sort(column.begin(), column.begin() + count);
    consensus[axis] = 0.5 * (column[static_cast<size_t>((count - 1) / 2)] + column[static_cast<size_t>(count / 2)]);
  }
  Vector4 lowered;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double disagreement = (body_velocities.row(leg).transpose() - consensus).norm();
    lowered[leg] = trust[leg] / (1.0 + std::pow(disagreement / slip_speed, 4));
  }
  return lowered;
}

namespace {

// the filter's state (FilterStateVector of cheetah3/signals/layouts.py)
constexpr int kPosition = filter_state::kPosition.start;
constexpr int kVelocity = filter_state::kVelocity.start;
constexpr int kFeet = filter_state::kFeet.start;

}  // namespace

PositionVelocityFilter::PositionVelocityFilter(double dt, const FilterNoise& noise) : dt_(dt), noise_(noise) {
  process_noise_.segment<3>(kPosition).setConstant(dt / 20.0 * noise.process_position);
  process_noise_.segment<3>(kVelocity).setConstant(dt * 9.8 / 20.0 * noise.process_velocity);
  process_noise_.segment<filter_state::kFeet.size>(kFeet).setConstant(dt * noise.process_foot);
}

void PositionVelocityFilter::Initial(const Vector3& position, const LegRows& foot_positions, Eigen::Ref<FilterVector> x,
                                     Eigen::Ref<FilterMatrix> P) {
  x.setZero();
  x.segment<3>(kPosition) = position;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    x.segment<3>(kFeet + 3 * leg) = foot_positions.row(leg).transpose();
  }
  P = FilterMatrix::Identity() * 1e-4;
}

void PositionVelocityFilter::Step(const Vector3& acceleration_world, const LegRows& feet_relative_world,
                                  const LegRows& feet_velocity_world, const Vector4& trust, Eigen::Ref<FilterVector> x,
                                  Eigen::Ref<FilterMatrix> P) const {
  // predict: x = A x + B a; P = A P A^T + Q, with A = I + dt (p <- v)
  x.segment<3>(kPosition) += dt_ * x.segment<3>(kVelocity);
  x.segment<3>(kVelocity) += dt_ * acceleration_world;
  P.middleRows<3>(kPosition) += dt_ * P.middleRows<3>(kVelocity);
  P.middleCols<3>(kPosition) += dt_ * P.middleCols<3>(kVelocity);
  FilterVector process = process_noise_;
  Eigen::Matrix<double, kFusedMeasurementSize, 1> y;
  Eigen::Matrix<double, kFusedMeasurementSize, 1> measurement_noise;
  // The four feet's velocity measurements all measure v, each with its own
  // isotropic noise: fused into one (their information adds), which updates
  // exactly as the four would.
  Vector3 weighted_velocity = Vector3::Zero();
  double information = 0.0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double suspicion = 1.0 + noise_.suspicion * (1.0 - trust[leg]);
    process.segment<3>(kFeet + 3 * leg) *= suspicion;
    measurement_noise.segment<3>(3 * leg).setConstant(noise_.measurement_position);
    y.segment<3>(3 * leg) = -feet_relative_world.row(leg).transpose();
    const Vector3 measured_velocity = -feet_velocity_world.row(leg).transpose();
    const Vector3 blended = trust[leg] * measured_velocity + (1.0 - trust[leg]) * x.segment<3>(kVelocity);
    const double leg_information = 1.0 / (noise_.measurement_velocity * suspicion);
    weighted_velocity += leg_information * blended;
    information += leg_information;
  }
  y.tail<3>() = weighted_velocity / information;
  measurement_noise.tail<3>().setConstant(1.0 / information);
  P.diagonal() += process;
  // update, with C's structure: rows p - p_foot_i for each leg, then v
  using Rows = Eigen::Matrix<double, kFusedMeasurementSize, kFilterSize, Eigen::RowMajor>;
  Eigen::Matrix<double, kFusedMeasurementSize, 1> innovation;
  Rows CP;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    innovation.segment<3>(3 * leg) = y.segment<3>(3 * leg) - (x.segment<3>(kPosition) - x.segment<3>(kFeet + 3 * leg));
    CP.middleRows<3>(3 * leg) = P.middleRows<3>(kPosition) - P.middleRows<3>(kFeet + 3 * leg);
  }
  innovation.tail<3>() = y.tail<3>() - x.segment<3>(kVelocity);
  CP.bottomRows<3>() = P.middleRows<3>(kVelocity);
  Eigen::Matrix<double, kFusedMeasurementSize, kFusedMeasurementSize> S;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    S.middleCols<3>(3 * leg) = CP.middleCols<3>(kPosition) - CP.middleCols<3>(kFeet + 3 * leg);
  }
  S.rightCols<3>() = CP.middleCols<3>(kVelocity);
  S.diagonal() += measurement_noise;
  const Eigen::Matrix<double, kFilterSize, kFusedMeasurementSize> gain = S.llt().solve(CP).transpose();
  x += gain * innovation;
  P -= gain * CP;
  P = (0.5 * (P + P.transpose())).eval();
}

}  // namespace cheetah3
