#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "arrays.hpp"
#include "cheetah3/leg_kinematics.hpp"
#include "cheetah3/robot_state.hpp"

namespace cheetah3::bindings {
namespace {

nb::dict LegStateDict(const LegState& legs, bool dynamics) {
  nb::dict out;
  out["foot_positions"] = ToNumpy(legs.foot_positions, {4, 3});
  out["foot_velocities"] = ToNumpy(legs.foot_velocities, {4, 3});
  out["foot_angular_velocities"] = ToNumpy(legs.foot_angular_velocities, {4, 3});
  if (dynamics) {
    Eigen::Matrix<double, 36, 1> jacobians;
    Eigen::Matrix<double, 36, 1> lambdas;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
      Eigen::Map<RowMajor3>(jacobians.data() + 9 * leg) = legs.jacobians[static_cast<size_t>(leg)];
      Eigen::Map<RowMajor3>(lambdas.data() + 9 * leg) = legs.operational_space_inertias[static_cast<size_t>(leg)];
    }
    out["jacobians"] = ToNumpy(jacobians, {4, 3, 3});
    out["operational_space_inertias"] = ToNumpy(lambdas, {4, 3, 3});
    out["bias_accelerations"] = ToNumpy(legs.bias_accelerations, {4, 3});
    out["coriolis_gravity"] = ToNumpy(legs.coriolis_gravity, {4, 3});
  }
  return out;
}

}  // namespace

void BindKinematics(nb::module_& m) {
  nb::class_<LegKinematics>(m, "LegKinematics",
                            "Per-leg kinematics and dynamics of the four legs (Pinocchio, body fixed).")
      .def(
          "__init__",
          [](LegKinematics* self, const std::string& urdf_path, const std::vector<std::string>& joint_names,
             const std::vector<std::string>& foot_frame_names, const InArray& armature) {
            new (self) LegKinematics(urdf_path, joint_names, foot_frame_names, Read<JointVector>(armature, "armature"));
          },
          nb::arg("urdf_path"), nb::arg("joint_names"), nb::arg("foot_frame_names"), nb::arg("armature"))
      .def(
          "evaluate",
          [](LegKinematics& self, const InArray& q, const InArray& qd, const InArray& gravity) {
            return LegStateDict(self.Evaluate(Read<JointVector>(q, "q"), Read<JointVector>(qd, "qd"),
                                              Read<Vector3>(gravity, "gravity_in_body")),
                                true);
          },
          nb::arg("q"), nb::arg("qd"), nb::arg("gravity_in_body"),
          "Every per-leg quantity at (q, qdot) as a dict of numpy arrays.")
      .def(
          "foot_motion",
          [](LegKinematics& self, const InArray& q, const InArray& qd) {
            return LegStateDict(self.FootMotion(Read<JointVector>(q, "q"), Read<JointVector>(qd, "qd")), false);
          },
          nb::arg("q"), nb::arg("qd"), "Foot positions, velocities and shank angular velocities.")
      .def(
          "foot_positions",
          [](LegKinematics& self, const InArray& q) {
            return ToNumpy(self.FootPositions(Read<JointVector>(q, "q")), {4, 3});
          },
          nb::arg("q"), "(4, 3) foot-sphere centres in the body frame (m).");
}

}  // namespace cheetah3::bindings
