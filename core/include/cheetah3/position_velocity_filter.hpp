// The linear Kalman filter for body position and velocity of the MIT
// reference implementation (MIT Cheetah-Software's
// LinearKFPositionVelocityEstimator), without its flat-ground
// pseudo-measurement, so that feet may stand on steps. State (18,
// FilterStateVector): body position p, body velocity v (world), the four
// foot positions (world). Process: p += v dt, v += a dt with the IMU
// acceleration (gravity removed); feet constant. Measurements per leg:
// p - p_foot = -R p_rel and v = -(omega x R p_rel + R J qdot) for a foot
// that does not move, trusted by contact phase and by agreement with the
// other stance feet: in swing, or near touchdown and lift-off, a foot's
// process and velocity noises grow by (1 + suspicion (1 - trust)) and its
// velocity measurement blends towards the current estimate; a stance foot
// whose kinematic velocity disagrees with the other stance feet's by more
// than about slip_speed is slipping (off a stair edge, on debris) and loses
// its trust the same way.
#pragma once

#include "cheetah3/config_structs.hpp"  // FilterNoise, generated
#include "cheetah3/signal_layouts.hpp"  // FilterStateVector's constants, generated
#include "cheetah3/types.hpp"

namespace cheetah3 {

constexpr int kFilterSize = filter_state::kSize;  // FilterStateVector of cheetah3/signals/layouts.py
// the feet's positions relative to the body, then their velocities fused into one
constexpr int kFusedMeasurementSize = 3 * kNumLegs + 3;
using FilterVector = Eigen::Matrix<double, kFilterSize, 1>;
using FilterMatrix = Eigen::Matrix<double, kFilterSize, kFilterSize, Eigen::RowMajor>;

// (4) trust in each foot's kinematics: 0 in swing, rising over the first
// `window` of stance and falling over the last, 1 in between.
Vector4 ContactTrust(const Vector4& contact, const Vector4& phase, double window);

// `trust` lowered for the feet whose implied body velocity (rows, world) is
// far from the trusted feet's median: trust / (1 + (d / slip_speed)^4).
Vector4 SlipTrust(const Vector4& trust, const LegRows& body_velocities, double slip_speed);

class PositionVelocityFilter {
 public:
  PositionVelocityFilter(double dt, const FilterNoise& noise);

  // (x, P) for a known pose (feet in world), at rest. x and P are written
  // in place (Eigen::Ref: a FilterVector and FilterMatrix, or numpy arrays
  // of their shapes).
  static void Initial(const Vector3& position, const LegRows& foot_positions, Eigen::Ref<FilterVector> x,
                      Eigen::Ref<FilterMatrix> P);

  // One predict + update of (x, P) in place: body acceleration (world,
  // gravity removed), feet relative to the body (R p_rel, world axes), the
  // feet's velocities relative to the body (world axes), trust per foot.
  void Step(const Vector3& acceleration_world, const LegRows& feet_relative_world, const LegRows& feet_velocity_world,
            const Vector4& trust, Eigen::Ref<FilterVector> x, Eigen::Ref<FilterMatrix> P) const;

  const FilterNoise& noise() const { return noise_; }

 private:
  double dt_;
  FilterNoise noise_;
  FilterVector process_noise_;  // the diagonal of Q before the feet's suspicion
};

}  // namespace cheetah3
