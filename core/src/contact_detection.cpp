#include "cheetah3/contact_detection.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace cheetah3 {
namespace {

double Clip(double x, double low, double high) { return std::min(std::max(x, low), high); }

// The pseudo-inverse with singular values below 1e-6 of the largest dropped
// (numpy's pinv with rcond = 1e-6).
Matrix3 PseudoInverse(const Matrix3& matrix) {
// GCC 12 sees Eigen's fixed-size SVD storage as maybe-uninitialized (it is
// written by the decomposition before it is read).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  const Eigen::JacobiSVD<Matrix3> svd(matrix, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vector3 singular = svd.singularValues();
  Vector3 inverse = Vector3::Zero();
  for (int i = 0; i < 3; ++i) {
    if (singular[i] > 1e-6 * singular[0]) {
      inverse[i] = 1.0 / singular[i];
    }
  }
  return svd.matrixV() * inverse.asDiagonal() * svd.matrixU().transpose();
#pragma GCC diagnostic pop
}

}  // namespace

DetectorStateVector PackDetectorState(const ContactDetectorState& state) {
  using namespace detector_state;
  DetectorStateVector vector;
  vector.segment<4>(kContact.start) = state.contact;
  vector.segment<4>(kProbability.start) = state.probability;
  vector.segment<4>(kScheduled.start) = state.scheduled;
  vector.segment<12>(kStood.start) = Eigen::Map<const JointVector>(state.stood.data());
  vector.segment<3>(kPlane.start) = state.plane;
  vector.segment<12>(kVelocity.start) = state.velocity;
  vector.segment<12>(kAcceleration.start) = state.acceleration;
  vector[kInitialized.start] = state.initialized ? 1.0 : 0.0;
  return vector;
}

ContactDetectorState UnpackDetectorState(const DetectorStateVector& vector) {
  using namespace detector_state;
  ContactDetectorState state;
  state.contact = vector.segment<4>(kContact.start);
  state.probability = vector.segment<4>(kProbability.start);
  state.scheduled = vector.segment<4>(kScheduled.start);
  Eigen::Map<JointVector>(state.stood.data()) = vector.segment<12>(kStood.start);
  state.plane = vector.segment<3>(kPlane.start);
  state.velocity = vector.segment<12>(kVelocity.start);
  state.acceleration = vector.segment<12>(kAcceleration.start);
  state.initialized = vector[kInitialized.start] > 0.5;
  return state;
}

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

double PhaseProbability(bool scheduled_contact, double phase, double sigma) {
  const double inside = NormalCdf(phase / sigma) + NormalCdf((1.0 - phase) / sigma) - 1.0;
  return scheduled_contact ? 0.5 + 0.5 * inside : 0.5 - 0.5 * inside;
}

double HeightProbability(double height_above_ground, double offset, double sigma) {
  return 1.0 - NormalCdf((height_above_ground - offset) / sigma);
}

double ForceProbability(double normal_force, double threshold, double sigma) {
  return NormalCdf((normal_force - threshold) / sigma);
}

double FuseProbabilities(double phase, double height, double force) {
  phase = Clip(phase, kPriorLow, kPriorHigh);
  height = Clip(height, kPriorLow, kPriorHigh);
  force = Clip(force, kForceLow, kForceHigh);
  const double yes = phase * height * force;
  const double no = (1.0 - phase) * (1.0 - height) * (1.0 - force);
  return yes / (yes + no);
}

LegRows GroundForces(const LegState& legs, const Matrix3& rotation, const JointVector& joint_torques,
                     const JointVector& joint_accelerations) {
  double smallest_determinant = INFINITY;
  for (const Matrix3& jacobian : legs.jacobians) {
    smallest_determinant = std::min(smallest_determinant, std::abs(jacobian.determinant()));
  }
  const bool regular = smallest_determinant > kSingularDeterminant;
  LegRows forces;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Matrix3& jacobian = legs.jacobians[static_cast<size_t>(leg)];
    const Vector3 residual = joint_torques.segment<3>(3 * leg) - legs.coriolis_gravity.row(leg).transpose();
    Vector3 operational;
    if (regular) {
      operational = -jacobian.transpose().partialPivLu().solve(residual);
    } else {
      // a pseudo-inverse: a straight (singular) leg gives a finite estimate
      operational = -(PseudoInverse(jacobian.transpose()) * residual);
    }
    const Vector3 foot_acceleration = jacobian * joint_accelerations.segment<3>(3 * leg);
    const Vector3 inertial = legs.operational_space_inertias[static_cast<size_t>(leg)] * foot_acceleration;
    forces.row(leg) = (rotation * (operational + inertial)).transpose();
  }
  return forces;
}

Vector3 FitGroundPlane(const LegRows& points) {
  const Vector3 center = points.colwise().mean().transpose();
  double sxx = kSlopePriorX;
  double syy = kSlopePriorY;
  double sxy = 0.0;
  double sxz = 0.0;
  double syz = 0.0;
  double dxx = 0.0;
  double dyy = 0.0;
  for (int i = 0; i < kNumLegs; ++i) {
    const double dx = points(i, 0) - center.x();
    const double dy = points(i, 1) - center.y();
    const double dz = points(i, 2) - center.z();
    dxx += dx * dx;
    dyy += dy * dy;
    sxy += dx * dy;
    sxz += dx * dz;
    syz += dy * dz;
  }
  sxx += dxx;
  syy += dyy;
  const double determinant = sxx * syy - sxy * sxy;
  const double b = (syy * sxz - sxy * syz) / determinant;
  const double c = (sxx * syz - sxy * sxz) / determinant;
  return {center.z() - b * center.x() - c * center.y(), b, c};
}

ContactDetector::ContactDetector(std::shared_ptr<LegKinematics> kinematics, const ContactDetectionConfig& config,
                                 double foot_radius, double period, double gravity)
    : kinematics_(std::move(kinematics)),
      config_(config),
      foot_radius_(foot_radius),
      period_(period),
      gravity_(gravity) {}

void ContactDetector::Update(const RobotStateVector& robot_state, const Vector4& scheduled_contact,
                             const Vector4& phase, const Vector4& stance_duration, const JointVector& joint_torques,
                             ContactDetectorState& state) const {
  if (!robot_state.allFinite() || !joint_torques.allFinite()) {
    return;  // a bad sample: hold the last decisions (the estimator flags it)
  }
  const ContactDetectionConfig& c = config_;
  const RobotState robot(robot_state);
  const LegState& legs =
      kinematics_->Evaluate(robot.joint_positions, robot.joint_velocities, robot.GravityInBody(gravity_));
  const Matrix3& rotation = robot.rotation;
  LegRows contact_points;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    contact_points.row(leg) =
        (robot.position + rotation * legs.foot_positions.row(leg).transpose() - Vector3(0.0, 0.0, foot_radius_))
            .transpose();
  }
  if (!state.initialized) {
    // The robot starts standing: every foot on the ground.
    state.stood = contact_points;
    state.plane = FitGroundPlane(contact_points);
    state.velocity = robot.joint_velocities;
    state.contact = scheduled_contact.unaryExpr([](double s) { return s > 0.5 ? 1.0 : 0.0; });
    state.scheduled = state.contact;
    state.initialized = true;
  }
  const double blend = period_ / (period_ + kAccelerationFilterTime);
  const JointVector accelerations = (robot.joint_velocities - state.velocity) / period_;
  state.acceleration += blend * (accelerations - state.acceleration);
  state.velocity = robot.joint_velocities;

  const LegRows forces = GroundForces(legs, rotation, joint_torques, state.acceleration);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const bool scheduled = scheduled_contact[leg] > 0.5;
    const Vector3 point = contact_points.row(leg).transpose();
    const double height = point.z() - PlaneHeight(state.plane, point.x(), point.y());
    const double normal_force = forces(leg, 2);
    const double probability = FuseProbabilities(PhaseProbability(scheduled, phase[leg], c.phase_sigma),
                                                 HeightProbability(height, c.height_offset, c.height_sigma),
                                                 ForceProbability(normal_force, c.force_threshold, c.force_sigma));
    const bool latched = state.contact[leg] > 0.5 && ((state.scheduled[leg] > 0.5) == scheduled);
    const bool overdue = phase[leg] * stance_duration[leg] * c.late_touchdown_speed > c.max_extension;
    const bool touched = probability > 0.5;
    const bool early = touched && phase[leg] >= c.early_phase && c.early_touchdown && height > c.early_min_height &&
                       height < c.early_height;
    const bool airborne = height > c.liftoff_height && normal_force < c.force_threshold;
    const bool lifted = airborne && !overdue && c.early_liftoff;
    bool detected = scheduled ? (((latched || touched) && !lifted) || overdue) : (latched || early);
    if (!c.enabled) {
      detected = scheduled;
    }
    // Where each foot stands still and loaded is the ground there.
    const Vector3 relative = rotation * legs.foot_positions.row(leg).transpose();
    const Vector3 foot_velocity = robot.linear_velocity + robot.angular_velocity.cross(relative) +
                                  rotation * legs.foot_velocities.row(leg).transpose();
    const bool still = foot_velocity.squaredNorm() < c.standing_speed * c.standing_speed;
    if (detected && still && normal_force > c.force_threshold) {
      state.stood.row(leg) = point.transpose();
    }
    state.contact[leg] = detected ? 1.0 : 0.0;
    state.scheduled[leg] = scheduled ? 1.0 : 0.0;
    state.probability[leg] = probability;
  }
  state.plane = FitGroundPlane(state.stood);
}

}  // namespace cheetah3
