#include <nanobind/eigen/dense.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "arrays.hpp"
#include "cheetah3/leg_kinematics.hpp"

namespace cheetah3::bindings {

void BindKinematics(nb::module_& m) {
  nb::class_<LegState>(m, "LegState",
                       "Per-leg quantities of the four legs (cheetah3/leg_kinematics.hpp names each field): (4, 3) "
                       "rows, and four 3 x 3 Jacobians and operational-space inertias.")
      .def(nb::init<>())
      .def_rw("foot_positions", &LegState::foot_positions)
      .def_rw("foot_velocities", &LegState::foot_velocities)
      .def_rw("jacobians", &LegState::jacobians)
      .def_rw("operational_space_inertias", &LegState::operational_space_inertias)
      .def_rw("bias_accelerations", &LegState::bias_accelerations)
      .def_rw("coriolis_gravity", &LegState::coriolis_gravity)
      .def_rw("foot_angular_velocities", &LegState::foot_angular_velocities);
  nb::class_<LegKinematics>(m, "LegKinematics",
                            "Per-leg kinematics and dynamics of the four legs (Pinocchio, body fixed).")
      .def(nb::init<const std::string&, const std::vector<std::string>&, const std::vector<std::string>&,
                    const JointVector&>(),
           nb::arg("urdf_path"), nb::arg("joint_names"), nb::arg("foot_frame_names"), nb::arg("armature"))
      .def("evaluate", &LegKinematics::Evaluate, nb::arg("q"), nb::arg("qd"), nb::arg("gravity_in_body"),
           "Every per-leg quantity at (q, qdot), a copy.")
      .def("foot_motion", &LegKinematics::FootMotion, nb::arg("q"), nb::arg("qd"),
           "A copy of the legs' state with its foot positions, velocities and shank angular velocities at (q, "
           "qdot); its other fields are the last evaluation's.")
      .def("foot_positions", &LegKinematics::FootPositions, nb::arg("q"),
           "(4, 3) foot-sphere centres in the body frame (m).");
}

}  // namespace cheetah3::bindings
