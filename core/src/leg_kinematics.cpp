#include "cheetah3/leg_kinematics.hpp"

#include <Eigen/LU>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody/visitor.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <stdexcept>

namespace cheetah3 {

namespace {

// What Evaluate reads of pinocchio::computeAllTerms, and nothing else: the
// joint placements oMi, velocities v and accelerations a at zero joint
// acceleration (without gravity), the world-aligned joint Jacobian J, the
// upper triangle of the mass matrix M (armature on its diagonal) and the
// nonlinear effects nle, by computeAllTerms' own expressions (so equal to
// it to the last bit); its centroidal terms, centre of mass, dJ and
// energies, which nothing here reads, are left out.
struct DynamicsForwardStep : public pinocchio::fusion::JointUnaryVisitorBase<DynamicsForwardStep> {
  using ArgsType =
      boost::fusion::vector<const pinocchio::Model&, pinocchio::Data&, const Eigen::VectorXd&, const Eigen::VectorXd&>;

  template <typename JointModel>
  static void algo(const pinocchio::JointModelBase<JointModel>& jmodel,
                   pinocchio::JointDataBase<typename JointModel::JointDataDerived>& jdata,
                   const pinocchio::Model& model, pinocchio::Data& data, const Eigen::VectorXd& q,
                   const Eigen::VectorXd& v) {
    const pinocchio::JointIndex i = jmodel.id();
    const pinocchio::JointIndex parent = model.parents[i];
    jmodel.calc(jdata.derived(), q, v);
    data.liMi[i] = model.jointPlacements[i] * jdata.M();
    data.v[i] = jdata.v();
    if (parent > 0) {
      data.oMi[i] = data.oMi[parent] * data.liMi[i];
      data.v[i] += data.liMi[i].actInv(data.v[parent]);
    } else {
      data.oMi[i] = data.liMi[i];
    }
    data.oYcrb[i] = data.oMi[i].act(model.inertias[i]);
    jmodel.jointCols(data.J) = data.oMi[i].act(jdata.S());
    data.a_gf[i] = data.a[i] = jdata.c() + (data.v[i] ^ jdata.v());
    if (parent > 0) {
      data.a[i] += data.liMi[i].actInv(data.a[parent]);
    }
    data.a_gf[i] += data.liMi[i].actInv(data.a_gf[parent]);
    data.h[i] = model.inertias[i] * data.v[i];
    data.f[i] = model.inertias[i] * data.a_gf[i] + data.v[i].cross(data.h[i]);
  }
};

struct DynamicsBackwardStep : public pinocchio::fusion::JointUnaryVisitorBase<DynamicsBackwardStep> {
  using ArgsType = boost::fusion::vector<const pinocchio::Model&, pinocchio::Data&>;

  template <typename JointModel>
  static void algo(const pinocchio::JointModelBase<JointModel>& jmodel,
                   pinocchio::JointDataBase<typename JointModel::JointDataDerived>& jdata,
                   const pinocchio::Model& model, pinocchio::Data& data) {
    const pinocchio::JointIndex i = jmodel.id();
    const pinocchio::JointIndex parent = model.parents[i];
    const auto joint_columns = jmodel.jointCols(data.J);
    auto momentum_columns = jmodel.jointCols(data.Ag);
    pinocchio::motionSet::inertiaAction(data.oYcrb[i], joint_columns, momentum_columns);
    data.M.block(jmodel.idx_v(), jmodel.idx_v(), jmodel.nv(), data.nvSubtree[i]).noalias() =
        joint_columns.transpose() * data.Ag.middleCols(jmodel.idx_v(), data.nvSubtree[i]);
    jmodel.jointVelocitySelector(data.nle) = jdata.S().transpose() * data.f[i];
    if (parent > 0) {
      data.oYcrb[parent] += data.oYcrb[i];
      data.f[parent] += data.liMi[i].act(data.f[i]);
    }
  }
};

}  // namespace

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
  data_.v[0].setZero();
  data_.a[0].setZero();
  data_.a_gf[0] = -model_.gravity;
  for (pinocchio::JointIndex i = 1; i < static_cast<pinocchio::JointIndex>(model_.njoints); ++i) {
    DynamicsForwardStep::run(model_.joints[i], data_.joints[i], DynamicsForwardStep::ArgsType(model_, data_, q_, v_));
  }
  for (pinocchio::JointIndex i = static_cast<pinocchio::JointIndex>(model_.njoints - 1); i > 0; --i) {
    DynamicsBackwardStep::run(model_.joints[i], data_.joints[i], DynamicsBackwardStep::ArgsType(model_, data_));
  }
  data_.M.diagonal() += model_.armature;
  constexpr auto kWorldAligned = pinocchio::LOCAL_WORLD_ALIGNED;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const size_t l = static_cast<size_t>(leg);
    const pinocchio::FrameIndex frame = foot_frames_[l];
    state_.foot_positions.row(leg) = pinocchio::updateFramePlacement(model_, data_, frame).translation().transpose();
    frame_jacobian_.setZero();
    pinocchio::getFrameJacobian(model_, data_, frame, kWorldAligned, frame_jacobian_);
    // The backward step fills the upper triangle of M; the legs' 3 x 3 blocks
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
  constexpr auto kWorldAligned = pinocchio::LOCAL_WORLD_ALIGNED;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const pinocchio::FrameIndex frame = foot_frames_[static_cast<size_t>(leg)];
    state_.foot_positions.row(leg) = pinocchio::updateFramePlacement(model_, data_, frame).translation().transpose();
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
