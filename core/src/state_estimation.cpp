#include "cheetah3/state_estimation.hpp"

#include <cmath>

namespace cheetah3 {

EstimatorStateVector PackEstimatorState(const EstimatorState& state) {
  using namespace estimator_state;
  EstimatorStateVector vector;
  vector.segment<kFilter.size>(kFilter.start) = state.x;
  vector.segment<kCovariance.size>(kCovariance.start) =
      Eigen::Map<const Eigen::Matrix<double, kCovariance.size, 1>>(state.P.data());
  vector[kInitialized.start] = state.initialized ? 1.0 : 0.0;
  vector[kRejected.start] = state.rejected_samples;
  return vector;
}

EstimatorState UnpackEstimatorState(const EstimatorStateVector& vector) {
  using namespace estimator_state;
  EstimatorState state;
  state.x = vector.segment<kFilter.size>(kFilter.start);
  Eigen::Map<Eigen::Matrix<double, kCovariance.size, 1>>(state.P.data()) =
      vector.segment<kCovariance.size>(kCovariance.start);
  state.initialized = vector[kInitialized.start] > 0.5;
  state.rejected_samples = vector[kRejected.start];
  return state;
}

StateEstimator::StateEstimator(std::shared_ptr<LegKinematics> kinematics, double foot_radius, double period,
                               const FilterNoise& noise, double gravity)
    : kinematics_(std::move(kinematics)), foot_radius_(foot_radius), filter_(period, noise), gravity_(gravity) {}

void StateEstimator::Update(const ImuSampleVector& imu, const JointEncoderVector& encoders, const Vector4& contact,
                            const Vector4& phase, EstimatorState& state, Eigen::Ref<RobotStateVector> estimate) const {
  const Vector4 raw_quaternion = imu.segment<4>(imu_sample::kQuaternion.start);
  const double quaternion_norm = std::sqrt(raw_quaternion.squaredNorm());
  if (!imu.allFinite() || !encoders.allFinite() || !(quaternion_norm > 0.5)) {
    state.rejected_samples += 1;
    return;
  }
  const JointVector q = encoders.head<kNumJoints>();
  const JointVector qd = encoders.tail<kNumJoints>();
  const Vector4 quaternion = raw_quaternion / quaternion_norm;
  const Matrix3 rotation = RotationFromQuaternion(quaternion);
  const Vector3 gyro = imu.segment<3>(imu_sample::kAngularVelocity.start);
  const LegState& legs = kinematics_->FootMotion(q, qd);
  // The stance foot's contact point, one foot radius below the sphere's
  // centre, is what stays still: the sphere rolls as the shank turns.
  const Vector3 down = -foot_radius_ * rotation.row(2).transpose();  // R^T (0, 0, -r)
  LegRows feet_relative;
  LegRows feet_velocity;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vector3 foot = legs.foot_positions.row(leg).transpose();
    feet_relative.row(leg) = (rotation * (foot + down)).transpose();
    // omega x p + J qdot + (omega + omega_shank) x down - omega x down
    const Vector3 relative_velocity = legs.foot_velocities.row(leg).transpose() + gyro.cross(foot) +
                                      legs.foot_angular_velocities.row(leg).transpose().cross(down);
    feet_velocity.row(leg) = (rotation * relative_velocity).transpose();
  }
  if (!state.initialized) {
    // The robot starts at rest with its feet on the ground at z = 0.
    const double height = -feet_relative.col(2).minCoeff();
    const Vector3 position(0.0, 0.0, height);
    LegRows feet_world = feet_relative;
    feet_world.rowwise() += position.transpose();
    PositionVelocityFilter::Initial(position, feet_world, state.x, state.P);
    state.initialized = true;
  } else {
    const Vector3 acceleration =
        rotation * imu.segment<3>(imu_sample::kSpecificForce.start) - Vector3(0.0, 0.0, gravity_);
    const FilterNoise& noise = filter_.noise();
    Vector4 trust = ContactTrust(contact, phase, noise.trust_window);
    trust = SlipTrust(trust, -feet_velocity, noise.slip_speed);
    filter_.Step(acceleration, feet_relative, feet_velocity, trust, state.x, state.P);
  }
  estimate.segment<4>(robot_state::kQuaternion.start) = quaternion;
  estimate.segment<3>(robot_state::kPosition.start) = state.x.segment<3>(filter_state::kPosition.start);
  estimate.segment<kNumJoints>(robot_state::kJointPositions.start) = q;
  estimate.segment<3>(robot_state::kAngularVelocity.start) = rotation * gyro;
  estimate.segment<3>(robot_state::kLinearVelocity.start) = state.x.segment<3>(filter_state::kVelocity.start);
  estimate.segment<kNumJoints>(robot_state::kJointVelocities.start) = qd;
}

}  // namespace cheetah3
