#include "cheetah3/leg_kinematics.hpp"

#include <Eigen/LU>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <stdexcept>

namespace cheetah3 {

LegKinematics::LegKinematics(const std::string& urdf_path, const std::vector<std::string>& joint_names,
                             const std::vector<std::string>& foot_frame_names, const JointVector& armature) {
  if (joint_names.size() != kNumJoints || foot_frame_names.size() != kNumLegs) {
    throw std::invalid_argument("LegKinematics: needs 12 joint names and 4 foot frame names");
  }
  pinocchio::urdf::buildModel(urdf_path, model_);
  for (int i = 0; i < kNumJoints; ++i) {
    const std::string& name = joint_names[static_cast<size_t>(i)];
    if (!model_.existJointName(name)) {
      throw std::invalid_argument(urdf_path + ": no joint " + name);
    }
    const auto& joint = model_.joints[model_.getJointId(name)];
    permutation_[static_cast<size_t>(i)] = joint.idx_q();
    model_.armature[joint.idx_v()] = armature[i];
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const std::string& name = foot_frame_names[static_cast<size_t>(leg)];
    if (!model_.existFrame(name)) {
      throw std::invalid_argument(urdf_path + ": no frame " + name);
    }
    foot_frames_[static_cast<size_t>(leg)] = model_.getFrameId(name);
  }
  data_ = pinocchio::Data(model_);
  q_ = Eigen::VectorXd::Zero(model_.nq);
  v_ = Eigen::VectorXd::Zero(model_.nv);
  frame_jacobian_ = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, model_.nv);
}

void LegKinematics::Load(const JointVector& q, const JointVector& qd) {
  for (int i = 0; i < kNumJoints; ++i) {
    q_[permutation_[static_cast<size_t>(i)]] = q[i];
    v_[permutation_[static_cast<size_t>(i)]] = qd[i];
  }
}

const LegState& LegKinematics::Evaluate(const JointVector& q, const JointVector& qd, const Vector3& gravity_in_body) {
  if (cached_ && q == cached_q_ && qd == cached_qd_ && gravity_in_body == cached_gravity_) {
    return state_;
  }
  Load(q, qd);
  model_.gravity.linear(gravity_in_body);
  pinocchio::computeAllTerms(model_, data_, q_, v_);
  pinocchio::updateFramePlacements(model_, data_);
  constexpr auto kWorldAligned = pinocchio::LOCAL_WORLD_ALIGNED;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const size_t l = static_cast<size_t>(leg);
    const pinocchio::FrameIndex frame = foot_frames_[l];
    state_.foot_positions.row(leg) = data_.oMf[frame].translation().transpose();
    frame_jacobian_.setZero();
    pinocchio::getFrameJacobian(model_, data_, frame, kWorldAligned, frame_jacobian_);
    // computeAllTerms fills the upper triangle of M; the legs' 3 x 3 blocks
    // lie on the diagonal of the fixed-base mass matrix.
    Matrix3 mass_block;
    for (int row = 0; row < 3; ++row) {
      state_.coriolis_gravity(leg, row) = data_.nle[permutation_[l * 3 + static_cast<size_t>(row)]];
      for (int column = 0; column < 3; ++column) {
        const int i = permutation_[l * 3 + static_cast<size_t>(row)];
        const int j = permutation_[l * 3 + static_cast<size_t>(column)];
        state_.jacobians[l](row, column) = frame_jacobian_(row, j);
        mass_block(row, column) = i <= j ? data_.M(i, j) : data_.M(j, i);
      }
    }
    state_.bias_accelerations.row(leg) =
        pinocchio::getFrameClassicalAcceleration(model_, data_, frame, kWorldAligned).linear().transpose();
    state_.foot_angular_velocities.row(leg) =
        pinocchio::getFrameVelocity(model_, data_, frame, kWorldAligned).angular().transpose();
    const Matrix3& jacobian = state_.jacobians[l];
    const Matrix3 inverse_lambda = jacobian * mass_block.partialPivLu().solve(jacobian.transpose());
    state_.operational_space_inertias[l] =
        (inverse_lambda + kSingularityRegularization * Matrix3::Identity()).inverse();
    state_.foot_velocities.row(leg) = (jacobian * qd.segment<3>(3 * leg)).transpose();
  }
  cached_ = true;
  cached_q_ = q;
  cached_qd_ = qd;
  cached_gravity_ = gravity_in_body;
  return state_;
}

const LegState& LegKinematics::FootMotion(const JointVector& q, const JointVector& qd) {
  cached_ = false;  // the dynamics fields are not those of (q, qd)
  Load(q, qd);
  pinocchio::forwardKinematics(model_, data_, q_, v_);
  pinocchio::updateFramePlacements(model_, data_);
  constexpr auto kWorldAligned = pinocchio::LOCAL_WORLD_ALIGNED;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const pinocchio::FrameIndex frame = foot_frames_[static_cast<size_t>(leg)];
    state_.foot_positions.row(leg) = data_.oMf[frame].translation().transpose();
    const auto motion = pinocchio::getFrameVelocity(model_, data_, frame, kWorldAligned);
    state_.foot_velocities.row(leg) = motion.linear().transpose();
    state_.foot_angular_velocities.row(leg) = motion.angular().transpose();
  }
  return state_;
}

LegRows LegKinematics::FootPositions(const JointVector& q) {
  cached_ = false;
  Load(q, JointVector::Zero());
  pinocchio::framesForwardKinematics(model_, data_, q_);
  LegRows positions;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    positions.row(leg) = data_.oMf[foot_frames_[static_cast<size_t>(leg)]].translation().transpose();
  }
  return positions;
}

}  // namespace cheetah3
