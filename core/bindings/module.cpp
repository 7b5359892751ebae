// cheetah3._core: the per-tick laws of cheetah3 in C++ (see CMakeLists.txt).
#include <nanobind/nanobind.h>

#include "cheetah3/motor_protocol.hpp"

namespace nb = nanobind;

namespace cheetah3::bindings {
void BindKinematics(nb::module_& m);
void BindLaws(nb::module_& m);
void BindHardware(nb::module_& m);
}  // namespace cheetah3::bindings

NB_MODULE(_core, m) {
  m.doc() =
      "The per-tick (1 kHz) laws of cheetah3 in C++: leg kinematics and dynamics (Pinocchio), the swing and "
      "stance laws, contact detection and the ground plane, the Kalman filter and state estimator, the actuator "
      "model and the motor CAN codec.";
  // The laws are held by Drake systems (pybind11), which Python does not free
  // at interpreter exit: instances alive then are not leaks of ours.
  nb::set_leak_warnings(false);
  nb::exception<cheetah3::ProtocolError>(m, "ProtocolError", PyExc_ValueError);
  cheetah3::bindings::BindKinematics(m);
  cheetah3::bindings::BindLaws(m);
  cheetah3::bindings::BindHardware(m);
}
