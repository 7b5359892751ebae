// The robot state from what a real robot senses: orientation and angular
// velocity from the IMU, body position and velocity from the Kalman filter
// over the IMU acceleration and the stance legs' kinematics. A sample with a
// non-finite value (or no valid quaternion) is rejected and counted; the
// estimate is held. The estimate is not part of EstimatorState: it is the
// caller's (the system's published state group), read and written in place.
#pragma once

#include <memory>

#include "cheetah3/leg_kinematics.hpp"
#include "cheetah3/position_velocity_filter.hpp"
#include "cheetah3/robot_state.hpp"

namespace cheetah3 {

struct EstimatorState {
  FilterVector x = FilterVector::Zero();
  FilterMatrix P = FilterMatrix::Zero();
  bool initialized = false;
  double rejected_samples = 0;
};

// EstimatorState as one vector (EstimatorStateVector, a Drake discrete state).
static_assert(estimator_state::kFilter.size == kFilterSize);
static_assert(estimator_state::kCovariance.size == kFilterSize * kFilterSize);
EstimatorStateVector PackEstimatorState(const EstimatorState& state);
EstimatorState UnpackEstimatorState(const EstimatorStateVector& vector);

class StateEstimator {
 public:
  StateEstimator(std::shared_ptr<LegKinematics> kinematics, double foot_radius, double period, const FilterNoise& noise,
                 double gravity);

  // One tick from the IMU sample, the encoders and the detected contact
  // and phase of each leg (for the filter's trust). The first valid sample
  // initialises the filter: the robot at rest, its feet on the ground at z = 0.
  // A rejected sample leaves `estimate` as it was.
  void Update(const ImuSampleVector& imu, const JointEncoderVector& encoders, const Vector4& contact,
              const Vector4& phase, EstimatorState& state, Eigen::Ref<RobotStateVector> estimate) const;

 private:
  std::shared_ptr<LegKinematics> kinematics_;
  double foot_radius_;
  PositionVelocityFilter filter_;
  double gravity_;
};

}  // namespace cheetah3
