// Per-leg kinematics and dynamics of the four legs with Pinocchio, in the
// body frame with the body held fixed (the legs as a fixed-base tree), as
// the leg controllers of the paper treat them (Sec. II-D): foot position p_i,
// foot velocity J_i qdot_i, the 3 x 3 foot Jacobian J_i, the
// operational-space inertia Lambda_i = (J_i M_i^-1 J_i^T)^-1 (eq. 2), the
// bias acceleration Jdot_i qdot_i and the Coriolis + gravity torque
// C_i qdot_i + G_i (gravity in body coordinates).
#pragma once

#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <string>
#include <vector>

#include "cheetah3/types.hpp"

namespace cheetah3 {

// 1/kg added to J M^-1 J^T, so that a straight (singular) leg has a large
// but finite apparent mass (at most 1e6 kg along the leg).
constexpr double kSingularityRegularization = 1e-6;

struct LegState {
  LegRows foot_positions = LegRows::Zero();                 // m, foot-sphere centres
  LegRows foot_velocities = LegRows::Zero();                // m/s, relative to the body
  LegMatrices jacobians = ZeroMatrices();                   // d p_i / d q_i
  LegMatrices operational_space_inertias = ZeroMatrices();  // kg
  LegRows bias_accelerations = LegRows::Zero();             // m/s^2, Jdot qdot
  LegRows coriolis_gravity = LegRows::Zero();               // N m, C qdot + G per leg
  LegRows foot_angular_velocities = LegRows::Zero();        // rad/s, of the shank relative to the body
};

class LegKinematics {
 public:
  // The fixed-base leg model of the URDF at `urdf_path`; `joint_names` (12,
  // canonical order) and `foot_frame_names` (4) name what the laws read;
  // `armature` (12) is each joint's reflected rotor inertia (kg m^2).
  LegKinematics(const std::string& urdf_path, const std::vector<std::string>& joint_names,
                const std::vector<std::string>& foot_frame_names, const JointVector& armature);

  // Every field of LegState at (q, qdot) with gravity `gravity_in_body`
  // (m/s^2, body axes). Remembers its last result: a second call with the
  // same arguments (the leg controller and the contact detector in one
  // tick) returns it without computing again.
  const LegState& Evaluate(const JointVector& q, const JointVector& qd, const Vector3& gravity_in_body);

  // Foot positions, velocities and shank angular velocities only (what the
  // state estimator needs); the other fields of the result are left as they
  // were.
  const LegState& FootMotion(const JointVector& q, const JointVector& qd);

  // Foot positions only.
  LegRows FootPositions(const JointVector& q);

  int num_positions() const { return model_.nq; }

 private:
  void Load(const JointVector& q, const JointVector& qd);

  pinocchio::Model model_;
  pinocchio::Data data_;
  std::array<int, kNumJoints> permutation_{};  // Pinocchio q index of each canonical joint
  std::array<pinocchio::FrameIndex, kNumLegs> foot_frames_{};
  Eigen::VectorXd q_;
  Eigen::VectorXd v_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> frame_jacobian_;
  LegState state_;
  bool cached_ = false;
  JointVector cached_q_ = JointVector::Zero();
  JointVector cached_qd_ = JointVector::Zero();
  Vector3 cached_gravity_ = Vector3::Zero();
};

}  // namespace cheetah3
