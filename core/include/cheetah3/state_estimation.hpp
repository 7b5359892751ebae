// The robot state from what a real robot senses: orientation and angular
// velocity from the IMU, body position and velocity from the Kalman filter
// over the IMU acceleration and the stance legs' kinematics. A sample with a
// non-finite value (or no valid quaternion) is rejected and counted; the
// estimate is held.
#pragma once

#include <memory>

#include "cheetah3/leg_kinematics.hpp"
#include "cheetah3/position_velocity_filter.hpp"
#include "cheetah3/robot_state.hpp"

namespace cheetah3 {

namespace imu_sample {
constexpr int kSize = 10;
constexpr Slice kQuaternion{0, 4};     // (w, x, y, z), the IMU's own attitude
constexpr Slice kGyro{4, 3};           // body frame (rad/s)
constexpr Slice kAccelerometer{7, 3};  // specific force, body frame (m/s^2)
}  // namespace imu_sample

using ImuVector = Eigen::Matrix<double, imu_sample::kSize, 1>;
using EncoderVector = Eigen::Matrix<double, 2 * kNumJoints, 1>;  // positions, then velocities

struct EstimatorState {
  RobotStateVector estimate = RobotStateVector::Zero();
  FilterVector x = FilterVector::Zero();
  FilterMatrix P = FilterMatrix::Zero();
  bool initialized = false;
  double rejected_samples = 0;
};

// Layout of EstimatorState as one vector (a Drake discrete state); the
// covariance row-major.
namespace estimator_state {
constexpr int kSize = robot_state::kSize + kFilterSize + kFilterSize * kFilterSize + 2;
constexpr Slice kEstimate{0, robot_state::kSize};
constexpr Slice kFilter{robot_state::kSize, kFilterSize};
constexpr Slice kCovariance{robot_state::kSize + kFilterSize, kFilterSize * kFilterSize};
constexpr Slice kInitialized{kCovariance.start + kCovariance.size, 1};
constexpr Slice kRejected{kInitialized.start + 1, 1};
}  // namespace estimator_state
using EstimatorStateVector = Eigen::Matrix<double, estimator_state::kSize, 1>;
EstimatorStateVector PackEstimatorState(const EstimatorState& state);
EstimatorState UnpackEstimatorState(const EstimatorStateVector& vector);

class StateEstimator {
 public:
  StateEstimator(std::shared_ptr<LegKinematics> kinematics, double foot_radius, double period, const FilterNoise& noise,
                 double gravity);

  // One tick from the IMU sample, the encoders and the detected contact
  // and phase of each leg (for the filter's trust). The first valid sample
  // initialises the filter: the robot at rest, its feet on the ground at z = 0.
  void Update(const ImuVector& imu, const EncoderVector& encoders, const Vector4& contact, const Vector4& phase,
              EstimatorState& state) const;

 private:
  std::shared_ptr<LegKinematics> kinematics_;
  double foot_radius_;
  PositionVelocityFilter filter_;
  double gravity_;
};

}  // namespace cheetah3
