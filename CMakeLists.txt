# The compiled core of cheetah3: the per-tick (1 kHz) laws in C++17, built
# by scikit-build-core during `pip install` into the extension module
# cheetah3._core (nanobind), against Pinocchio's C++ API from the pin wheel.
cmake_minimum_required(VERSION 3.18)
project(cheetah3_core LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)

# Pinocchio, Eigen, Boost and urdfdom come as cmeel wheels (pin, cmeel-eigen,
# cmeel-urdfdom-headers) under site-packages/cmeel.prefix.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
  OUTPUT_VARIABLE CMEEL_PREFIX
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
list(APPEND CMAKE_PREFIX_PATH "${CMEEL_PREFIX}")
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_VARIABLE nanobind_ROOT
  OUTPUT_STRIP_TRAILING_WHITESPACE)
find_package(nanobind CONFIG REQUIRED)
find_package(pinocchio REQUIRED)

# The signal layouts, defined once in cheetah3/signals/layouts.py, as C++
# constants (cheetah3/signal_layouts.hpp in the build folder).
set(GENERATED_INCLUDE "${CMAKE_CURRENT_BINARY_DIR}/generated")
add_custom_command(
  OUTPUT "${GENERATED_INCLUDE}/cheetah3/signal_layouts.hpp"
  COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/core/generate_signal_layouts.py"
          "${CMAKE_CURRENT_SOURCE_DIR}/cheetah3/signals/layouts.py" "${GENERATED_INCLUDE}/cheetah3/signal_layouts.hpp"
  DEPENDS core/generate_signal_layouts.py cheetah3/signals/layouts.py
  COMMENT "Generating the signal layouts")
# The configuration structs the core holds, defined once in
# cheetah3/estimation/estimation_config.py and cheetah3/controller_config.py,
# and their bindings.
add_custom_command(
  OUTPUT "${GENERATED_INCLUDE}/cheetah3/config_structs.hpp" "${GENERATED_INCLUDE}/cheetah3/config_bindings.hpp"
  COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/core/generate_config_structs.py"
          "${CMAKE_CURRENT_SOURCE_DIR}" "${GENERATED_INCLUDE}/cheetah3/config_structs.hpp"
          "${GENERATED_INCLUDE}/cheetah3/config_bindings.hpp"
  DEPENDS core/generate_config_structs.py cheetah3/estimation/estimation_config.py cheetah3/controller_config.py
          cheetah3/config_fields.py
  COMMENT "Generating the configuration structs")
add_custom_target(signal_layouts DEPENDS "${GENERATED_INCLUDE}/cheetah3/signal_layouts.hpp"
                                         "${GENERATED_INCLUDE}/cheetah3/config_structs.hpp"
                                         "${GENERATED_INCLUDE}/cheetah3/config_bindings.hpp")

# The laws, one source per concept; warnings are errors in our code (the
# dependencies' headers are system headers).
add_library(cheetah3_laws STATIC
  core/src/actuator_model.cpp
  core/src/condensed_qp.cpp
  core/src/contact_detection.cpp
  core/src/file_descriptor.cpp
  core/src/footstep_placement.cpp
  core/src/gait_schedule.cpp
  core/src/leg_control.cpp
  core/src/leg_controller.cpp
  core/src/leg_kinematics.cpp
  core/src/motor_bus_exchange.cpp
  core/src/motor_firmware.cpp
  core/src/motor_protocol.cpp
  core/src/pipelined_round.cpp
  core/src/position_velocity_filter.cpp
  core/src/pyramid_qp.cpp
  core/src/reference_trajectory.cpp
  core/src/robot_state.cpp
  core/src/safety_limits.cpp
  core/src/stance_leg_law.cpp
  core/src/state_estimation.cpp
  core/src/swing_leg_law.cpp
  core/src/swing_trajectory.cpp
  core/src/unix_datagram_address.cpp
  core/src/unix_datagram_folder.cpp
  core/src/unix_datagram_peer.cpp
  core/src/vectornav_packet.cpp)
target_include_directories(cheetah3_laws PUBLIC core/include "${GENERATED_INCLUDE}")
add_dependencies(cheetah3_laws signal_layouts)
target_link_libraries(cheetah3_laws PUBLIC pinocchio::pinocchio)
# Pinocchio's target brings OpenMP, with which Eigen runs a product of more
# than a few hundred rows on a pool of threads: on a busy 2-core machine the
# MPC's condensed cost of 240 columns then took 24 ms instead of 2. The laws
# run in the caller's thread, and nowhere else.
target_compile_definitions(cheetah3_laws PUBLIC EIGEN_DONT_PARALLELIZE)
set_target_properties(cheetah3_laws PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(cheetah3_laws PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Werror)

nanobind_add_module(_core NB_STATIC
  core/bindings/module.cpp
  core/bindings/bind_hardware.cpp
  core/bindings/bind_kinematics.cpp
  core/bindings/bind_laws.cpp)
target_link_libraries(_core PRIVATE cheetah3_laws)
# the generated bindings (config_bindings.hpp) use the bindings' array helpers
target_include_directories(_core PRIVATE core/bindings)
target_compile_options(_core PRIVATE -Wall -Wextra -Werror)
# The module sits in site-packages/cheetah3 (wheel and editable install
# alike); Pinocchio's libraries in site-packages/cmeel.prefix/lib.
set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
install(TARGETS _core LIBRARY DESTINATION cheetah3)
