#include <nanobind/eigen/dense.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/tuple.h>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "arrays.hpp"
#include "cheetah3/actuator_model.hpp"
#include "cheetah3/condensed_qp.hpp"
#include "cheetah3/config_bindings.hpp"
#include "cheetah3/contact_detection.hpp"
#include "cheetah3/footstep_placement.hpp"
#include "cheetah3/gait_schedule.hpp"
#include "cheetah3/leg_control.hpp"
#include "cheetah3/leg_controller.hpp"
#include "cheetah3/position_velocity_filter.hpp"
#include "cheetah3/pyramid_qp.hpp"
#include "cheetah3/reference_trajectory.hpp"
#include "cheetah3/stance_leg_law.hpp"
#include "cheetah3/state_estimation.hpp"
#include "cheetah3/swing_leg_law.hpp"
#include "cheetah3/swing_trajectory.hpp"

namespace cheetah3::bindings {
namespace {

using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// The laws of a leg (eq. 1-4, the swing trajectory) and the leg control law
// that applies them, as the core declares them.
void BindLegControl(nb::module_& m) {
  nb::class_<SwingReference>(
      m, "SwingReference", "One foot's swing reference (world; from in_body_frame, relative to the body in its axes).")
      .def_rw("position", &SwingReference::position)
      .def_rw("velocity", &SwingReference::velocity)
      .def_rw("acceleration", &SwingReference::acceleration);
  m.def("swing_trajectory", &SwingTrajectory, nb::arg("start"), nb::arg("target"), nb::arg("height"), nb::arg("phase"),
        nb::arg("duration"), nb::arg("horizontal_fraction"), nb::arg("ramp_fraction"),
        "One foot's reference at `phase` of its swing (cheetah3/swing_trajectory.hpp).");
  m.def("in_body_frame", &InBodyFrame, nb::arg("world"), nb::arg("body_position"), nb::arg("rotation"),
        nb::arg("body_velocity"), nb::arg("angular_velocity"),
        "A world reference relative to the moving, turning body, in its axes (cheetah3/swing_trajectory.hpp).");
  m.def("swing_leg_torques", &SwingLegTorques, nb::arg("legs"), nb::arg("leg"), nb::arg("position_reference"),
        nb::arg("velocity_reference"), nb::arg("acceleration_reference"), nb::arg("swing"),
        "Leg `leg`'s joint torques (3) of eq. 1-3 (cheetah3/swing_leg_law.hpp).");
  m.def("stance_leg_torques", &StanceLegTorques, nb::arg("legs"), nb::arg("leg"), nb::arg("rotation"),
        nb::arg("force_world"), nb::arg("planted_velocity"), nb::arg("foot_damping"),
        "Leg `leg`'s joint torques (3) of eq. 4 with the foot damping (cheetah3/stance_leg_law.hpp).");
  nb::class_<LegControlConfig>(m, "LegControlConfig",
                               "What the leg control law is built from (cheetah3/leg_control.hpp names each field).")
      .def(nb::init<>())
      .def_rw("swing", &LegControlConfig::swing)
      .def_rw("stance", &LegControlConfig::stance)
      .def_rw("contact_detection", &LegControlConfig::contact_detection)
      .def_rw("period", &LegControlConfig::period)
      .def_rw("gravity", &LegControlConfig::gravity)
      .def_rw("effort_limits", &LegControlConfig::effort_limits)
      .def_rw("hip_positions", &LegControlConfig::hip_positions);
  nb::class_<LegSchedule>(m, "LegSchedule", "What the gait clock says of each leg now (cheetah3/leg_control.hpp).")
      .def(nb::init<>())
      .def_rw("contact", &LegSchedule::contact)
      .def_rw("phase", &LegSchedule::phase)
      .def_rw("stance_duration", &LegSchedule::stance_duration)
      .def_rw("swing_duration", &LegSchedule::swing_duration)
      .def_rw("swing_height", &LegSchedule::swing_height)
      .def_rw("horizontal_fraction", &LegSchedule::horizontal_fraction);
  nb::class_<LegControlMemory>(m, "LegControlMemory", "What the leg control law remembers between ticks.")
      .def(nb::init<>())
      .def_rw("liftoff", &LegControlMemory::liftoff)
      .def_rw("last_contact", &LegControlMemory::last_contact)
      .def_rw("swing_targets", &LegControlMemory::swing_targets);
  nb::class_<LegControlLaw>(m, "LegControlLaw",
                            "Per leg, swing control (eq. 1-3) or ground-force control (eq. 4) by the detected "
                            "contact, one tick at a time.")
      .def(nb::init<std::shared_ptr<LegKinematics>, const LegControlConfig&>(), nb::arg("kinematics"),
           nb::arg("config"))
      .def("update", &LegControlLaw::Update, nb::arg("robot_state"), nb::arg("schedule"), nb::arg("foot_forces"),
           nb::arg("footholds"), nb::arg("contact"), nb::arg("memory"),
           "The joint torques (12) of one tick; updates `memory` in place.");
}

void BindLegController(nb::module_& m) {
  m.def(
      "gait_leg_state",
      [](double period, const InArray& offsets, const InArray& duty_factors, double t) {
        const GaitLegState s =
            GaitLegStateAt({period, Read<Vector4>(offsets, "offsets"), Read<Vector4>(duty_factors, "duty_factors")}, t);
        return nb::make_tuple(ToNumpy(s.contact, {4}), ToNumpy(s.phase, {4}), ToNumpy(s.time_to_touchdown, {4}));
      },
      nb::arg("period"), nb::arg("offsets"), nb::arg("duty_factors"), nb::arg("t"),
      "(contact, phase, time to touchdown) of the 4 legs at time t of a gait.");
  m.def(
      "gait_contacts_at",
      [](double period, const InArray& offsets, const InArray& duty_factors, const InArray& times) {
        const GaitTiming timing{period, Read<Vector4>(offsets, "offsets"), Read<Vector4>(duty_factors, "duty_factors")};
        Eigen::Matrix<double, Eigen::Dynamic, kNumLegs, Eigen::RowMajor> contacts(
            static_cast<Eigen::Index>(times.size()), kNumLegs);
        for (std::size_t i = 0; i < times.size(); ++i) {
          contacts.row(static_cast<Eigen::Index>(i)) =
              GaitContactAt(timing, times.data()[i]).cast<double>().transpose();
        }
        return ToNumpy(contacts, {times.size(), 4});
      },
      nb::arg("period"), nb::arg("offsets"), nb::arg("duty_factors"), nb::arg("times"),
      "(n, 4) contact of each leg at each of the n times.");
  nb::class_<GaitSchedules>(m, "GaitSchedules", "A gait clock's gaits and its contact schedule (gait_schedule.hpp).")
      .def(
          "__init__",
          [](GaitSchedules* self, const InArray& periods, const InArray& offsets, const InArray& duty_factors) {
            const std::size_t count = periods.size();
            CheckSize(offsets.size(), static_cast<long>(count * kNumLegs), "offsets");
            CheckSize(duty_factors.size(), static_cast<long>(count * kNumLegs), "duty_factors");
            std::vector<GaitTiming> gaits;
            for (std::size_t g = 0; g < count; ++g) {
              gaits.push_back({periods.data()[g], Eigen::Map<const Vector4>(offsets.data() + kNumLegs * g),
                               Eigen::Map<const Vector4>(duty_factors.data() + kNumLegs * g)});
            }
            new (self) GaitSchedules(std::move(gaits));
          },
          nb::arg("periods"), nb::arg("offsets"), nb::arg("duty_factors"),
          "The gaits' periods (n), and their legs' offsets and duty factors (n x 4).")
      .def(
          "contact_schedule",
          [](const GaitSchedules& self, int active, double cycle_start, double phase_shift, int incoming,
             double boundary, double entered, double t, double step, OutArray schedule) {
            if (schedule.size() % kNumLegs != 0) {
              throw nb::value_error("schedule: expected 4 values a step");
            }
            Eigen::Map<ContactRows> rows(schedule.data(), static_cast<Eigen::Index>(schedule.size() / kNumLegs),
                                         kNumLegs);
            self.ContactSchedule(active, cycle_start, phase_shift, incoming, boundary, entered, t, step, rows);
          },
          nb::arg("active"), nb::arg("cycle_start"), nb::arg("phase_shift"), nb::arg("incoming"), nb::arg("boundary"),
          nb::arg("entered"), nb::arg("t"), nb::arg("step"), nb::arg("schedule").noconvert(),
          "Writes the contact schedule (4 a step, its steps as many as it holds) in place "
          "(GaitSchedules::ContactSchedule).");
  nb::class_<LegController>(m, "LegController",
                            "The leg controller's tick: the gait's schedule now, contact detection, then swing or "
                            "stance control per leg.")
      .def(nb::init<std::shared_ptr<LegKinematics>, const LegControlConfig&, double, int>(), nb::arg("kinematics"),
           nb::arg("control"), nb::arg("foot_radius"), nb::arg("horizon"),
           "The tick of the law of `control`, its contact detection by control.contact_detection.")
      .def(
          "update",
          [](const LegController& self, double t, const InArray& robot_state, const InArray& gait, const InArray& plan,
             const InArray& measured_torques, OutArray torques, OutArray legs, OutArray swing_targets,
             OutArray planned_forces, OutArray memory) {
            CheckSize(plan.size(), self.plan_size(), "plan");
            const auto robot = Read<RobotStateVector>(robot_state, "robot_state");
            if (!robot.allFinite() || !AllFinite(plan)) {
              return false;  // nothing written: the caller holds the joints
            }
            auto memory_values = Writable<TickMemoryVector>(memory, "memory");
            auto legs_values = Writable<LegStateVector>(legs, "legs");
            auto targets = Writable<LegRows>(swing_targets, "swing_targets");
            auto forces = Writable<LegRows>(planned_forces, "planned_forces");
            TickMemoryVector state = memory_values;
            LegStateVector leg_values;
            LegRows target_values = targets;
            LegRows force_values;
            auto torque_values = Writable<JointVector>(torques, "torques");
            torque_values = self.Update(t, robot, Read<GaitTimingVector>(gait, "gait"), plan.data(),
                                        Read<JointVector>(measured_torques, "measured_torques"), state, leg_values,
                                        target_values, force_values);
            memory_values = state;
            legs_values = leg_values;
            targets = target_values;
            forces = force_values;
            // a finite state can lie beyond the law's arithmetic (joint speeds of 1e160 rad/s: NaN torques)
            return torque_values.allFinite();
          },
          nb::arg("t"), nb::arg("robot_state"), nb::arg("gait"), nb::arg("plan"), nb::arg("measured_torques"),
          nb::arg("torques").noconvert(), nb::arg("legs").noconvert(), nb::arg("swing_targets").noconvert(),
          nb::arg("planned_forces").noconvert(), nb::arg("memory").noconvert(),
          "One tick; writes the torques (12), the legs' state (LegStateVector), the swing targets (12) and the "
          "plan's forces of the current step (12) in place, and updates the memory (TickMemoryVector). False, with "
          "nothing written, when the robot state or the plan is not finite; False too when the law's torques are not "
          "(a finite state beyond its arithmetic), which the caller replaces.");
}

void BindContactDetection(nb::module_& m) {
  m.attr("SLOPE_PRIORS") = nb::make_tuple(kSlopePriorX, kSlopePriorY);
  m.attr("SINGULAR_DETERMINANT") = kSingularDeterminant;
  nb::class_<ContactDetectorState>(m, "ContactDetectorState",
                                   "What the contact detector keeps between ticks (cheetah3/contact_detection.hpp).")
      .def(nb::init<>())
      .def_rw("contact", &ContactDetectorState::contact)
      .def_rw("probability", &ContactDetectorState::probability)
      .def_rw("scheduled", &ContactDetectorState::scheduled)
      .def_rw("stood", &ContactDetectorState::stood)
      .def_rw("plane", &ContactDetectorState::plane)
      .def_rw("velocity", &ContactDetectorState::velocity)
      .def_rw("acceleration", &ContactDetectorState::acceleration)
      .def_rw("initialized", &ContactDetectorState::initialized);
  m.def("pack_detector_state", &PackDetectorState, nb::arg("state"), "The state as a DetectorStateVector.");
  m.def("unpack_detector_state", &UnpackDetectorState, nb::arg("vector"), "A DetectorStateVector's state.");
  nb::class_<ContactDetector>(m, "ContactDetector", "Fused contact detection and the ground plane, one tick at a time.")
      .def(nb::init<std::shared_ptr<LegKinematics>, const ContactDetectionConfig&, double, double, double>(),
           nb::arg("kinematics"), nb::arg("config"), nb::arg("foot_radius"), nb::arg("period"), nb::arg("gravity"))
      .def("update", &ContactDetector::Update, nb::arg("robot_state"), nb::arg("scheduled_contact"), nb::arg("phase"),
           nb::arg("stance_duration"), nb::arg("joint_torques"), nb::arg("state"),
           "One tick of the detector; updates `state` in place.");
  m.def("phase_probability", &PhaseProbability, nb::arg("scheduled"), nb::arg("phase"), nb::arg("sigma"));
  m.def("height_probability", &HeightProbability, nb::arg("height"), nb::arg("offset"), nb::arg("sigma"));
  m.def("force_probability", &ForceProbability, nb::arg("force"), nb::arg("threshold"), nb::arg("sigma"));
  m.def("fuse_probabilities", &FuseProbabilities, nb::arg("phase"), nb::arg("height"), nb::arg("force"));
  m.def("fit_ground_plane", &FitGroundPlane, nb::arg("points"),
        "(a, b, c) of z = a + b x + c y through four points (4, 3).");
  m.def("ground_forces", &GroundForces, nb::arg("legs"), nb::arg("rotation"), nb::arg("joint_torques"),
        nb::arg("joint_accelerations"), "(4, 3) world-frame ground forces on the feet implied by the joint torques.");
}

void BindEstimation(nb::module_& m) {
  nb::class_<PositionVelocityFilter>(m, "PositionVelocityFilter",
                                     "The position and velocity Kalman filter over the stance legs' kinematics.")
      .def(nb::init<double, const FilterNoise&>(), nb::arg("dt"), nb::arg("noise"))
      .def_static("initial", &PositionVelocityFilter::Initial, nb::arg("position"), nb::arg("foot_positions"),
                  nb::arg("x"), nb::arg("P"), "(x, P) for a known pose, at rest, written in place.")
      .def("step", &PositionVelocityFilter::Step, nb::arg("acceleration_world"), nb::arg("feet_relative_world"),
           nb::arg("feet_velocity_world"), nb::arg("trust"), nb::arg("x"), nb::arg("P"),
           "One predict + update of (x, P), in place.");
  m.def("contact_trust", &ContactTrust, nb::arg("contact"), nb::arg("phase"), nb::arg("window"));
  m.def("slip_trust", &SlipTrust, nb::arg("trust"), nb::arg("body_velocities"), nb::arg("slip_speed"));
  nb::class_<StateEstimator>(m, "StateEstimator", "The robot state from the IMU, the encoders and the contacts.")
      .def(nb::init<std::shared_ptr<LegKinematics>, double, double, const FilterNoise&, double>(),
           nb::arg("kinematics"), nb::arg("foot_radius"), nb::arg("period"), nb::arg("noise"), nb::arg("gravity"))
      .def(
          "update",
          [](const StateEstimator& self, OutArray state, OutArray estimate, const InArray& imu, const InArray& encoders,
             const InArray& leg_state) {
            auto values = Writable<EstimatorStateVector>(state, "state");
            auto published = Writable<RobotStateVector>(estimate, "estimate");
            const auto legs = Read<LegStateVector>(leg_state, "leg_state");
            EstimatorState unpacked = UnpackEstimatorState(values);
            self.Update(Read<ImuSampleVector>(imu, "imu"), Read<JointEncoderVector>(encoders, "joint_encoders"),
                        legs.segment<leg_state::kContact.size>(leg_state::kContact.start),
                        legs.segment<leg_state::kPhase.size>(leg_state::kPhase.start), unpacked, published);
            values = PackEstimatorState(unpacked);
          },
          nb::arg("state").noconvert(), nb::arg("estimate").noconvert(), nb::arg("imu"), nb::arg("joint_encoders"),
          nb::arg("leg_state"),
          "One tick on the estimator's state vector (EstimatorStateVector) and its estimate (RobotStateVector, "
          "37), both in place, from the IMU (10), the encoders (24) and the leg controller's leg state "
          "(LegStateVector: its detected contacts and phases); a rejected sample leaves the estimate as it was.");
}

using Columns = nb::ndarray<const std::int64_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

// The condensed QP's problem over arrays that outlive it (the call's arguments).
CondensedQpProblem ReadProblem(const InArray& x0, const InArray& reference, const InArray& yaws, double state_yaw,
                               const InArray& feet, const Columns& columns, double mass,
                               const InArray& inertia_body_inverse, double dt, const InArray& state_weights,
                               double force_weight, double force_scale) {
  const int k = static_cast<int>(yaws.size());
  CheckSize(x0.size(), kSrbStateSize, "x0");
  CheckSize(reference.size(), kSrbStateSize * k, "reference");
  CheckSize(feet.size(), 3 * kNumLegs * k, "feet");
  CheckSize(state_weights.size(), kSrbStateSize, "state_weights");
  if (inertia_body_inverse.size() != 9 && inertia_body_inverse.size() != static_cast<std::size_t>(9 * k)) {
    const std::string message = "inertia_body_inverse: expected (3, 3), or (k, 3, 3) one per step, got " +
                                std::to_string(inertia_body_inverse.size()) + " values";
    throw nb::value_error(message.c_str());
  }
  const int c = static_cast<int>(columns.size());
  for (int i = 0; i < c; ++i) {
    if (columns.data()[i] < 0 || columns.data()[i] >= 3 * kNumLegs * k) {
      throw nb::value_error("columns: a force variable beyond the horizon's");
    }
  }
  return {k,
          x0.data(),
          reference.data(),
          yaws.data(),
          state_yaw,
          feet.data(),
          columns.data(),
          c,
          mass,
          inertia_body_inverse.data(),
          inertia_body_inverse.size() == 9 ? 0 : 9,
          dt,
          state_weights.data(),
          force_weight,
          force_scale};
}

template <typename Function>
void DefProblemFunction(nb::module_& m, const char* name, Function function, const char* doc) {
  m.def(
      name,
      [function](const InArray& x0, const InArray& reference, const InArray& yaws, double state_yaw,
                 const InArray& feet, const Columns& columns, double mass, const InArray& inertia_body_inverse,
                 double dt, const InArray& state_weights, double force_weight, double force_scale) {
        return function(ReadProblem(x0, reference, yaws, state_yaw, feet, columns, mass, inertia_body_inverse, dt,
                                    state_weights, force_weight, force_scale));
      },
      nb::arg("x0"), nb::arg("reference"), nb::arg("yaws"), nb::arg("state_yaw"), nb::arg("feet"), nb::arg("columns"),
      nb::arg("mass"), nb::arg("inertia_body_inverse"), nb::arg("dt"), nb::arg("state_weights"),
      nb::arg("force_weight"), nb::arg("force_scale"), doc);
}

std::size_t Size(long n) { return static_cast<std::size_t>(n); }

// Binds `name`(H, g, mu, f_min, f_max) -> (U, solved, active): `solve` of
// the condensed QP on numpy's H (c x c) and g (c), the sizes checked.
template <typename Solve>
void DefCondensedQpSolve(nb::module_& m, const char* name, Solve solve, const char* doc) {
  m.def(
      name,
      [solve](const InArray& H, const InArray& g, double mu, double f_min, double f_max) {
        const long c = static_cast<long>(g.size());
        CheckSize(H.size(), c * c, "H");
        Eigen::VectorXd U(c);
        const PyramidQpResult result = solve(Eigen::Map<const Eigen::MatrixXd>(H.data(), c, c),
                                             Eigen::Map<const Eigen::VectorXd>(g.data(), c), mu, f_min, f_max, U);
        return std::make_tuple(ToNumpy(U, {Size(c)}), result.solved, result.active);
      },
      nb::arg("H"), nb::arg("g"), nb::arg("mu"), nb::arg("f_min"), nb::arg("f_max"), doc);
}

void BindCondensedQp(nb::module_& m) {
  DefProblemFunction(
      m, "condensed_cost",
      [](const CondensedQpProblem& problem) {
        const int c = problem.num_columns;
        Eigen::MatrixXd H(c, c);
        Eigen::VectorXd g(c);
        CondensedCost(problem, H, g);
        return std::make_pair(ToNumpy(H, {Size(c), Size(c)}), ToNumpy(g, {Size(c)}));
      },
      "H (c x c) and g (c) of the condensed QP (eq. 31-32) over the given force columns, from the model's structure.");
  DefProblemFunction(
      m, "condensed_prediction",
      [](const CondensedQpProblem& problem) {
        const long rows = kSrbStateSize * problem.horizon;
        RowMatrix A_qp(rows, kSrbStateSize);
        RowMatrix B_qp(rows, problem.num_columns);
        CondensedPrediction(problem, A_qp, B_qp);
        return std::make_pair(ToNumpy(A_qp, {Size(rows), Size(kSrbStateSize)}),
                              ToNumpy(B_qp, {Size(rows), Size(problem.num_columns)}));
      },
      "A_qp (13k x 13) and B_qp (13k x c) of eq. 27 over the given force columns (x0 and the reference unused).");
  DefProblemFunction(
      m, "condensed_gradient_maps",
      [](const CondensedQpProblem& problem) {
        const long c = problem.num_columns;
        const long references = kSrbStateSize * problem.horizon;
        RowMatrix G_x(c, kSrbStateSize);
        RowMatrix G_ref(c, references);
        CondensedGradientMaps(problem, G_x, G_ref);
        return std::make_pair(ToNumpy(G_x, {Size(c), Size(kSrbStateSize)}),
                              ToNumpy(G_ref, {Size(c), Size(references)}));
      },
      "G_x (c x 13) and G_ref (c x 13k) with g = G_x x0 + G_ref vec(reference), g of eq. 32 (x0 and the reference "
      "unused).");
  m.def(
      "srb_model",
      [](double state_yaw, double yaw, const InArray& feet, double mass, const InArray& inertia_body_inverse,
         double dt) {
        CheckSize(feet.size(), 3 * kNumLegs, "feet");
        SrbMatrix A;
        SrbInputMatrix B;
        const Matrix3 inverse = Read<RowMajor3>(inertia_body_inverse, "inertia_body_inverse");
        if (dt > 0.0) {
          DiscreteModel(state_yaw, yaw, feet.data(), mass, inverse, dt, A, B);
        } else {
          ContinuousModel(state_yaw, yaw, feet.data(), mass, inverse, A, B);
        }
        return std::make_pair(ToNumpy(A, {Size(kSrbStateSize), Size(kSrbStateSize)}),
                              ToNumpy(B, {Size(kSrbStateSize), Size(3 * kNumLegs)}));
      },
      nb::arg("state_yaw"), nb::arg("yaw"), nb::arg("feet"), nb::arg("mass"), nb::arg("inertia_body_inverse"),
      nb::arg("dt"),
      "(A, B) of the single rigid body (eq. 16-17; 13 x 13, 13 x 12): A_c(state_yaw) and B_c(feet, yaw) for dt 0, "
      "else their zero-order hold over dt (eq. 25-26). feet: (4, 3) from the CoM, world (m).");
  DefCondensedQpSolve(
      m, "interior_minimizer",
      [](const auto& H, const auto& g, double mu, double f_min, double f_max, Eigen::Ref<Eigen::VectorXd> U) {
        return PyramidQpResult{InteriorMinimizer(H, g, mu, f_min, f_max, U), 0, 0};
      },
      "(U, inside, 0): U = -H^-1 g (H symmetric positive definite) and whether each force triple lies in the "
      "friction pyramid (|u_x|, |u_y| <= mu u_z, f_min <= u_z <= f_max): then U solves the QP.");
  DefCondensedQpSolve(
      m, "pyramid_qp",
      [](const auto& H, const auto& g, double mu, double f_min, double f_max, Eigen::Ref<Eigen::VectorXd> U) {
        return SolvePyramidQp(H, g, mu, f_min, f_max, U);
      },
      "(U, solved, active): the minimiser of 1/2 U^T H U + g^T U (H symmetric positive definite) with each force "
      "triple in the friction pyramid (|u_x|, |u_y| <= mu u_z, f_min <= u_z <= f_max), exactly, by the dual "
      "active-set method (cheetah3/pyramid_qp.hpp); `active` constraints bind at it (0: the unconstrained "
      "minimiser); not solved: H not positive definite or an input not finite.");
}

void BindActuators(nb::module_& m) {
  m.attr("HYDRAULIC_FULL_TORQUE_SPEED_FRACTION") = kHydraulicFullTorqueSpeedFraction;
  nb::class_<JointActuatorParameters>(m, "JointActuatorParameters",
                                      "One joint's actuator (cheetah3/actuator_model.hpp names each field): the "
                                      "fields its kind (electric or hydraulic) does not use are ignored.")
      .def(nb::init<>())
      .def_rw("electric", &JointActuatorParameters::electric)
      .def_rw("gear_ratio", &JointActuatorParameters::gear_ratio)
      .def_rw("motor_torque_limit", &JointActuatorParameters::motor_torque_limit)
      .def_rw("torque_constant", &JointActuatorParameters::torque_constant)
      .def_rw("resistance", &JointActuatorParameters::resistance)
      .def_rw("voltage", &JointActuatorParameters::voltage)
      .def_rw("torque_limit", &JointActuatorParameters::torque_limit)
      .def_rw("speed_limit", &JointActuatorParameters::speed_limit);
  nb::class_<ActuatorParameters>(m, "ActuatorParameters", "The actuators of the joints (abad, hip, knee).")
      .def(nb::init<>())
      .def_rw("joints", &ActuatorParameters::joints)
      .def_rw("enabled", &ActuatorParameters::enabled);
  nb::class_<ActuatorModel>(m, "ActuatorModel", "The leg actuators' torque-speed limits, one per joint.")
      .def(nb::init<const ActuatorParameters&>(), nb::arg("parameters"))
      .def(
          "delivered_torques",
          [](const ActuatorModel& self, const InArray& commanded, const InArray& joint_velocities) {
            return ToNumpy(self.DeliveredTorques(Read<JointVector>(commanded, "commanded"),
                                                 Read<JointVector>(joint_velocities, "joint_velocities")),
                           {12});
          },
          nb::arg("commanded"), nb::arg("joint_velocities"))
      .def(
          "torque_limits",
          [](const ActuatorModel& self, const InArray& joint_velocities, const InArray& effort_limits) {
            JointVector lower, upper;
            self.TorqueLimits(Read<JointVector>(joint_velocities, "joint_velocities"),
                              Read<JointVector>(effort_limits, "effort_limits"), lower, upper);
            return std::make_pair(ToNumpy(lower, {12}), ToNumpy(upper, {12}));
          },
          nb::arg("joint_velocities"), nb::arg("effort_limits"));
}

// What the MPC plans on besides the robot's state: the reference (Sec.
// IV-B) and the footholds (eq. 33).
void BindPlanningTargets(nb::module_& m) {
  m.def(
      "reference_trajectory",
      [](const InArray& x0, double vx, double vy, double yaw_rate, double body_height, double dt, int horizon,
         double ground_height, double com_height_offset, double slope_x, double slope_y, double pitch_with_slope,
         double yaw_rate_correction) {
        if (horizon < 1) {
          throw std::invalid_argument("reference_trajectory: the horizon must be at least one step");
        }
        ReferenceRows reference(horizon, srb_state::kSize);
        ReferenceTrajectory(Read<SrbStateVector>(x0, "x0"), {vx, vy, yaw_rate, body_height}, dt,
                            {ground_height, com_height_offset, slope_x, slope_y, pitch_with_slope}, yaw_rate_correction,
                            reference);
        return ToNumpy(reference, {static_cast<std::size_t>(horizon), static_cast<std::size_t>(srb_state::kSize)});
      },
      nb::arg("x0"), nb::arg("vx"), nb::arg("vy"), nb::arg("yaw_rate"), nb::arg("body_height"), nb::arg("dt"),
      nb::arg("horizon"), nb::arg("ground_height"), nb::arg("com_height_offset"), nb::arg("slope_x"),
      nb::arg("slope_y"), nb::arg("pitch_with_slope"), nb::arg("yaw_rate_correction"),
      "(horizon, 13) reference states of MPC steps 1..horizon (reference_trajectory.hpp).");
  m.def(
      "footstep_targets",
      [](const InArray& body_position, double yaw, const InArray& body_velocity, const InArray& command_velocity,
         double command_yaw_rate, const InArray& hip_positions, const InArray& time_to_touchdown,
         const InArray& stance_durations, double velocity_feedback_gain, double max_offset, double ground_height) {
        const LegRows targets = FootstepTargets(
            Read<Vector3>(body_position, "body_position"), yaw, Read<Vector3>(body_velocity, "body_velocity"),
            Read<Eigen::Vector2d>(command_velocity, "command_velocity"), command_yaw_rate,
            Read<LegRows>(hip_positions, "hip_positions"), Read<Vector4>(time_to_touchdown, "time_to_touchdown"),
            Read<Vector4>(stance_durations, "stance_durations"), {velocity_feedback_gain, max_offset}, ground_height);
        return ToNumpy(targets, {4, 3});
      },
      nb::arg("body_position"), nb::arg("yaw"), nb::arg("body_velocity"), nb::arg("command_velocity"),
      nb::arg("command_yaw_rate"), nb::arg("hip_positions"), nb::arg("time_to_touchdown"), nb::arg("stance_durations"),
      nb::arg("velocity_feedback_gain"), nb::arg("max_offset"), nb::arg("ground_height"),
      "(4, 3) world-frame touchdown targets of the feet (footstep_placement.hpp).");
  nb::class_<FootholdPlanner>(m, "FootholdPlanner",
                              "FootstepPlanner's footholds of an instant (footstep_placement.hpp).")
      .def(
          "__init__",
          [](FootholdPlanner* self, const InArray& hip_positions, double velocity_feedback_gain, double max_offset,
             double foot_height) {
            new (self) FootholdPlanner{
                Read<LegRows>(hip_positions, "hip_positions"), {velocity_feedback_gain, max_offset}, foot_height};
          },
          nb::arg("hip_positions"), nb::arg("velocity_feedback_gain"), nb::arg("max_offset"), nb::arg("foot_height"))
      .def(
          "footholds",
          [](const FootholdPlanner& self, const InArray& robot_state, const InArray& command,
             const InArray& gait_timing, const InArray& leg_state, double t, OutArray footholds) {
            auto out = Writable<LegRows>(footholds, "footholds");
            LegRows values;
            FootholdsOfInstant(self, Read<RobotStateVector>(robot_state, "robot_state"),
                               Read<OperatorCommandVector>(command, "command"),
                               Read<GaitTimingVector>(gait_timing, "gait_timing"),
                               Read<LegStateVector>(leg_state, "leg_state"), t, values);
            out = values;
          },
          nb::arg("robot_state"), nb::arg("command"), nb::arg("gait_timing"), nb::arg("leg_state"), nb::arg("t"),
          nb::arg("footholds").noconvert(),
          "Writes the footholds (12: per foot, world frame, the foot-sphere centre) of time t in place.");
}

}  // namespace

void BindLaws(nb::module_& m) {
  BindConfigStructs(m);
  BindLegControl(m);
  BindLegController(m);
  BindContactDetection(m);
  BindEstimation(m);
  BindCondensedQp(m);
  BindActuators(m);
  BindPlanningTargets(m);
}

}  // namespace cheetah3::bindings
