// Contact detection by probabilistic fusion, in the spirit of the paper's
// ref. [25] (Bledt et al., ICRA 2018): three independent estimates of
// whether a foot is on the ground (the gait schedule, the foot's height
// above the ground, the vertical ground force the joint torques imply),
// fused by multiplying their odds; and the ground under the robot, a plane
// z = a + b x + c y through where the feet last stood, loaded and still.
#pragma once

#include <memory>

#include "cheetah3/config_structs.hpp"  // ContactDetectionConfig, generated
#include "cheetah3/leg_kinematics.hpp"
#include "cheetah3/robot_state.hpp"

namespace cheetah3 {

// What the detector keeps between ticks.
struct ContactDetectorState {
  Vector4 contact = Vector4::Zero();               // the decisions, 1 or 0
  Vector4 probability = Vector4::Zero();           // the fused probabilities
  Vector4 scheduled = Vector4::Zero();             // the scheduled contact the decisions were made under
  LegRows stood = LegRows::Zero();                 // world: each foot's contact point where it last stood
  Vector3 plane = Vector3::Zero();                 // (a, b, c) of z = a + b x + c y
  JointVector velocity = JointVector::Zero();      // joint speeds of the last tick
  JointVector acceleration = JointVector::Zero();  // filtered joint accelerations
  bool initialized = false;
};

// ContactDetectorState as one vector (DetectorStateVector, a Drake discrete state).
DetectorStateVector PackDetectorState(const ContactDetectorState& state);
ContactDetectorState UnpackDetectorState(const DetectorStateVector& vector);

// Bounds on each estimate before fusion: the schedule and the foot height are
// weak evidence (a foot can land early on a stair it did not know of, or late
// off a step), the force implied by the torques is strong evidence.
constexpr double kPriorLow = 0.1;
constexpr double kPriorHigh = 0.9;
constexpr double kForceLow = 1e-3;
constexpr double kForceHigh = 1.0 - 1e-3;
// Above this |det J| (m^3) the plain inverse of J^T equals the rcond = 1e-6
// pseudo-inverse for legs under 0.7 m; below it the pseudo-inverse is used.
constexpr double kSingularDeterminant = 1e-5;
// Ridge penalties on the ground plane's slopes along x and y (m^2).
constexpr double kSlopePriorX = 0.01;
constexpr double kSlopePriorY = 0.2;
constexpr double kAccelerationFilterTime = 0.005;  // s

double NormalCdf(double x);
// P(contact) from the schedule: near 1 mid-stance, near 0 mid-swing, one
// half at the scheduled touchdown and lift-off.
double PhaseProbability(bool scheduled_contact, double phase, double sigma);
// P(contact) from the foot's height above the ground (m).
double HeightProbability(double height_above_ground, double offset, double sigma);
// P(contact) from the estimated upward ground force (N).
double ForceProbability(double normal_force, double threshold, double sigma);
// The three as independent evidence: the product of their odds, each first bounded.
double FuseProbabilities(double phase, double height, double force);

// (4, 3) world-frame forces of the ground on the feet implied by the joint
// torques: M qddot + C qdot + G = tau + J^T R^T f solved for f, with
// J^-T M qddot = Lambda J qddot.
LegRows GroundForces(const LegState& legs, const Matrix3& rotation, const JointVector& joint_torques,
                     const JointVector& joint_accelerations);

// (a, b, c) of z = a + b x + c y through the points (least squares about
// their mean, the slopes pulled towards level).
Vector3 FitGroundPlane(const LegRows& points);
inline double PlaneHeight(const Vector3& plane, double x, double y) { return plane[0] + plane[1] * x + plane[2] * y; }

class ContactDetector {
 public:
  ContactDetector(std::shared_ptr<LegKinematics> kinematics, const ContactDetectionConfig& config, double foot_radius,
                  double period, double gravity);

  // One tick: the decisions and the ground plane in `state` from the robot
  // state, the schedule (contact, phase, stance durations) and the torques
  // the motors deliver. A non-finite robot state or torque holds the last
  // decisions.
  void Update(const RobotStateVector& robot_state, const Vector4& scheduled_contact, const Vector4& phase,
              const Vector4& stance_duration, const JointVector& joint_torques, ContactDetectorState& state) const;

  const ContactDetectionConfig& config() const { return config_; }

 private:
  std::shared_ptr<LegKinematics> kinematics_;
  ContactDetectionConfig config_;
  double foot_radius_;
  double period_;
  double gravity_;
};

}  // namespace cheetah3
