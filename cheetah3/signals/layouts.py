"""The layout of every vector signal and vector state of the controller,
defined once, by name, in the manner of Drake's named vectors.

Each Layout is the one definition of its vector: the compiled core's C++
constants come from it (core/generate_signal_layouts.py writes
`cheetah3/signal_layouts.hpp` from this file when the core is built), and so
do the Python accessors (cheetah3.signals.named_vector: `state.quaternion()`,
`plan.set_forces(...)`). This module imports nothing but the standard
library, so that the build can read it before the core exists.

A field holds `size` entries, or `size` entries per MPC step of the horizon
for a field marked `per_step` (the MPC's plan): such a layout's offsets then
depend on the horizon k.

Modes and states that are not quantities (operator modes, the supervisor's
state, gait indices) are not in these vectors: they travel as abstract
(integer or enum) values.
"""

from __future__ import annotations

import dataclasses
import functools

NUM_LEGS = 4
NUM_JOINTS = 12


@dataclasses.dataclass(frozen=True)
class Field:
    """One named part of a vector: `size` entries (per MPC step when
    `per_step`), what they hold and their units."""

    name: str
    size: int
    doc: str
    per_step: bool = False


@dataclasses.dataclass(frozen=True, eq=False)
class Layout:
    """A named vector: its Python class name, the C++ namespace of its
    constants, what it is, and its fields in order. Each is defined once, and
    is known by its identity (its hash too: the caches of its offsets look
    it up on every vector made, and hashing its fields cost 5 us a time)."""

    class_name: str
    cpp_name: str
    doc: str
    fields: tuple[Field, ...]

    @functools.cached_property
    def per_step(self) -> bool:
        """Whether the layout depends on the MPC horizon."""
        return any(field.per_step for field in self.fields)

    def offsets(self, horizon: int = 0) -> dict[str, tuple[int, int]]:
        """name -> (start, size) of each field, for a horizon of `horizon`
        MPC steps (only used by per-step fields). The same dict for the same
        horizon (vectors are made every tick): do not change it."""
        return self._offsets(horizon if self.per_step else 0)

    @functools.cache  # noqa: B019 (the layouts live as long as the program)
    def _offsets(self, horizon: int) -> dict[str, tuple[int, int]]:
        if self.per_step and horizon < 1:
            raise ValueError(f"{self.class_name}: the layout needs the MPC horizon (at least 1), got {horizon}")
        result, start = {}, 0
        for field in self.fields:
            size = field.size * horizon if field.per_step else field.size
            result[field.name] = (start, size)
            start += size
        return result

    @functools.cache  # noqa: B019 (as _offsets)
    def size(self, horizon: int = 0) -> int:
        return sum(size for _, size in self.offsets(horizon).values())


SRB_STATE = Layout(
    "SrbStateVector",
    "srb_state",
    "The single rigid body's state of the MPC (Sec. III, eq. 17): what the condensed QP plans on, here and in "
    "the compiled core.",
    (
        Field("orientation", 3, "Euler angles Theta (roll, pitch, yaw) (rad)"),
        Field("com_position", 3, "the centre of mass p, world (m; the robot state's position is the body origin)"),
        Field("angular_velocity", 3, "omega, world axes (rad/s)"),
        Field("linear_velocity", 3, "pdot, the centre of mass's velocity, world (m/s)"),
        Field("gravity", 1, "the constant gravity state, -g (m/s^2)"),
    ),
)

FILTER_STATE = Layout(
    "FilterStateVector",
    "filter_state",
    "The state estimator's Kalman filter state (position and velocity filter): the body and the four feet.",
    (
        Field("position", 3, "body origin, world (m)"),
        Field("velocity", 3, "body origin velocity, world (m/s)"),
        Field("feet", 3 * NUM_LEGS, "the four feet, leg by leg, world (m)"),
    ),
)
FILTER_SIZE = FILTER_STATE.size()


ROBOT_STATE = Layout(
    "RobotStateVector",
    "robot_state",
    "The robot's state, laid out as Drake's floating-base state: what a plant, a state estimator or the robot's "
    "hardware produce, and what every controller system reads.",
    (
        Field("quaternion", 4, "body orientation (w, x, y, z), body to world"),
        Field("position", 3, "body origin in world (m)"),
        Field("joint_positions", NUM_JOINTS, "canonical joint order (rad)"),
        Field("angular_velocity", 3, "body angular velocity, world axes (rad/s)"),
        Field("linear_velocity", 3, "body origin velocity, world axes (m/s)"),
        Field("joint_velocities", NUM_JOINTS, "canonical joint order (rad/s)"),
    ),
)

IMU_SAMPLE = Layout(
    "ImuSampleVector",
    "imu_sample",
    "One IMU sample, as the simulated IMU and the VectorNav driver give it.",
    (
        Field("quaternion", 4, "orientation (w, x, y, z), body to world, the IMU's own attitude"),
        Field("angular_velocity", 3, "body frame (rad/s), the gyroscope"),
        Field("specific_force", 3, "acceleration minus gravity, body frame (m/s^2), the accelerometer"),
    ),
)

JOINT_ENCODERS = Layout(
    "JointEncoderVector",
    "joint_encoders",
    "The joint encoders' sample.",
    (
        Field("positions", NUM_JOINTS, "canonical joint order (rad)"),
        Field("velocities", NUM_JOINTS, "canonical joint order (rad/s)"),
    ),
)

OPERATOR_COMMAND = Layout(
    "OperatorCommandVector",
    "operator_command",
    "What the operator asks for (Sec. IV-B): the velocity in the body's heading frame, the yaw rate and the "
    "body height.",
    (
        Field("vx", 1, "forward speed, body heading frame (m/s)"),
        Field("vy", 1, "sideways speed, body heading frame (m/s)"),
        Field("yaw_rate", 1, "rad/s"),
        Field("body_height", 1, "of the body origin above the ground (m)"),
    ),
)

LEG_STATE = Layout(
    "LegStateVector",
    "leg_state",
    "What the leg controller's tick publishes of each leg (FR, FL, HR, HL): its contact detection on the gait's "
    "schedule, and the ground plane.",
    (
        Field("contact", NUM_LEGS, "detected contact, 1 or 0"),
        Field("phase", NUM_LEGS, "progress through the scheduled stance or swing, [0, 1]"),
        Field("scheduled", NUM_LEGS, "the gait's contact, 1 or 0"),
        Field("surprise", NUM_LEGS, "detected - scheduled: +1 a foot down early, -1 late or lifted off early"),
        Field("probability", NUM_LEGS, "the fused contact probability"),
        Field("ground_plane", 3, "(a, b, c) of the ground z = a + b x + c y, world (m, -, -)"),
    ),
)

GAIT_TIMING = Layout(
    "GaitTimingVector",
    "gait_timing",
    "The active gait's timing, as the gait clock publishes it: from it and the time, every tick's schedule "
    "(Sec. II-C). It changes only when the gait does.",
    (
        Field("cycle_start", 1, "when the gait's first cycle began (s)"),
        Field("period", 1, "of one gait cycle (s)"),
        Field("offsets", NUM_LEGS, "where each leg's stance begins, fraction of the cycle in [0, 1)"),
        Field("duty_factors", NUM_LEGS, "the part of the cycle each leg stands, [0, 1]"),
        Field("swing_height", 1, "apex of the swing above the lift-off and touchdown line (m)"),
        Field("horizontal_fraction", 1, "the part of the swing in which the foot covers its horizontal travel"),
        Field("mpc_step", 1, "the MPC's step for this gait (s)"),
        Field("foothold_offsets", 2 * NUM_LEGS, "(x, y) per leg added to the nominal footholds, body frame (m)"),
        Field("mpc_steps", 1, "the steps the MPC plans over for this gait: its horizon, at most the layouts'"),
    ),
)

MPC_PLAN = Layout(
    "MpcPlanVector",
    "mpc_plan",
    "The MPC's published plan: the ground reaction forces of its k steps and the footholds it planned with, "
    "stamped with the time of the state it was planned from and its step; from that time on, step j's forces "
    "apply over [time + j step, time + (j + 1) step).",
    (
        Field("forces", 3 * NUM_LEGS, "per step and foot, world-frame forces of the ground on the robot (N)", True),
        Field("footholds", 3 * NUM_LEGS, "per foot, the next touchdown, world frame, foot-sphere centre (m)"),
        Field("time", 1, "when the state it was planned from was sampled (s; -inf before the first plan)"),
        Field("step", 1, "the length of each of its steps (s)"),
        Field(
            "heading",
            1,
            "the held heading at `time` (rad): the commanded yaw rate's integral, from which the next plan's "
            "continues (NaN: none, the next starts from the measured yaw)",
        ),
        Field(
            "heading_error",
            1,
            "the held heading less the measured yaw at `time`, low-passed across plans (rad), from which the next "
            "plan's filter continues (NaN: none, the next starts from its unfiltered error)",
        ),
    ),
)

MPC_SOLVE_RECORD = Layout(
    "MpcSolveRecordVector",
    "mpc_solve_record",
    "The MPC's last update, for logs and statistics. `solve_time` and `update_time` are wall-clock measurements "
    "(the only entries of a run that depend on the machine: nothing reads them back into the run).",
    (
        Field("updates", 1, "how many plans have been made (a count)"),
        Field("time", 1, "of the last update (s)"),
        Field("solve_time", 1, "the planner's model, condensing and solve (s of wall time)"),
        Field("status", 1, "SolveStatus code of the last update"),
        Field("num_variables", 1, "decision variables of its QP (3 per stance foot-step)"),
        Field("update_time", 1, "the whole update, its inputs' evaluation included (s of wall time)"),
        Field("failures", 1, "how many updates have failed to solve (a count)"),
        Field("non_finite", 1, "how many updates found a non-finite input and kept the last plan (a count)"),
        Field("max_solve_time", 1, "the longest solve_time so far (s of wall time)"),
    ),
)

MPC_CADENCE = Layout(
    "MpcCadenceVector",
    "mpc_cadence",
    "The MPC's private bookkeeping of when the next plan is due.",
    (
        Field("surprise", NUM_LEGS, "the contact surprises the last plan was made with"),
        Field("regular_time", 1, "time of the last regular (gait-aligned) plan (s; -inf: due at once)"),
    ),
)

MPC_REQUEST = Layout(
    "MpcRequestVector",
    "mpc_request",
    "What one MPC update plans from, sampled at one instant: the robot's state, the reference, the contact "
    "schedule and the footholds of that instant, and the plan in use then (its warm start). A planner that runs "
    "beside the control loop (cheetah3.mpc.planner_process) gets it whole and needs nothing else.",
    (
        Field("time", 1, "when it was sampled (s): the plan's stamp"),
        Field("step", 1, "the MPC step to plan with (s)"),
        Field("steps", 1, "how many of the steps to plan over (the gait's horizon); the later ones plan no forces"),
        Field("robot_state", ROBOT_STATE.size(), "RobotStateVector of that instant"),
        Field("reference", 13, "per step, the reference single-rigid-body state", True),
        Field("contact_schedule", NUM_LEGS, "per step, 1 where a foot is planned in stance", True),
        Field("footholds", 3 * NUM_LEGS, "per foot, the next touchdown, world frame (m)"),
        Field("previous_forces", 3 * NUM_LEGS, "per step and foot, the forces of the plan in use (N)", True),
        Field("previous_time", 1, "the plan in use's stamp (s; -inf: none, plan cold)"),
        Field("previous_step", 1, "the plan in use's step (s)"),
        Field("heading", 1, "the held heading at `time` (rad; ReferenceTrajectory's heading)"),
        Field("heading_error", 1, "the low-passed heading error at `time` (rad; ReferenceTrajectory's heading_error)"),
    ),
)

MPC_SNAPSHOT = Layout(
    "MpcSnapshotVector",
    "mpc_snapshot",
    "The MPC's inputs at one instant, before its reference and footholds are made from them: what the loop sends "
    "a planner beside it (AsynchronousMpc), which makes the reference (ReferenceTrajectory), the footholds "
    "(FootstepPlanner) and then the MpcRequestVector itself, so that the loop's tick does none of it.",
    (
        Field("time", 1, "when it was sampled (s): the plan's stamp"),
        Field("step", 1, "the MPC step to plan with (s)"),
        Field("robot_state", ROBOT_STATE.size(), "RobotStateVector of that instant"),
        Field("command", OPERATOR_COMMAND.size(), "OperatorCommandVector of that instant"),
        Field("gait_timing", GAIT_TIMING.size(), "GaitTimingVector of that instant"),
        Field("leg_state", LEG_STATE.size(), "LegStateVector of that instant (its ground plane)"),
        Field("contact_schedule", NUM_LEGS, "per step, 1 where a foot is planned in stance", True),
        Field("previous_forces", 3 * NUM_LEGS, "per step and foot, the forces of the plan in use (N)", True),
        Field("previous_time", 1, "the plan in use's stamp (s; -inf: none, plan cold)"),
        Field("previous_step", 1, "the plan in use's step (s)"),
        Field("previous_heading", 1, "the plan in use's heading (rad; NaN: none)"),
        Field("previous_heading_error", 1, "the plan in use's heading_error (rad; NaN: none)"),
    ),
)

PLANNER_LINK = Layout(
    "PlannerLinkVector",
    "planner_link",
    "The link between the control loop and an MPC planner beside it (AsynchronousMpc): the plans asked for and "
    "delivered, and the fault that ends the run when the planner stops answering. Latencies are wall-clock "
    "measurements on a robot.",
    (
        Field("requested", 1, "plans asked for (a count)"),
        Field("delivered", 1, "plans that arrived and were put in use (a count)"),
        Field("late", 1, "of those, the ones that arrived after their own first step had ended (a count)"),
        Field("dropped", 1, "plans never used: skipped by the planner for a newer request, or overtaken (a count)"),
        Field("last_latency", 1, "the last delivered plan's arrival minus its stamp (s)"),
        Field("max_latency", 1, "the longest of those (s)"),
        Field("oldest_pending", 1, "the stamp of the oldest plan asked for and not yet arrived (s; NaN: none)"),
        Field(
            "fault",
            1,
            "PlannerFault code: 0 none, 1 the planner stopped (its process ended), 2 no plan within a horizon",
        ),
    ),
)

DETECTOR_STATE = Layout(
    "DetectorStateVector",
    "detector_state",
    "The contact detector's memory.",
    (
        Field("contact", NUM_LEGS, "the decisions, 1 or 0"),
        Field("probability", NUM_LEGS, "the fused contact probabilities"),
        Field("scheduled", NUM_LEGS, "the schedule's contact the decisions were made on"),
        Field("stood", 3 * NUM_LEGS, "where each foot last stood, loaded and still, world (m)"),
        Field("plane", 3, "the ground plane (a, b, c) through them"),
        Field("velocity", NUM_JOINTS, "the last joint velocities (rad/s)"),
        Field("acceleration", NUM_JOINTS, "the filtered joint accelerations (rad/s^2)"),
        Field("initialized", 1, "1 once the first tick has latched the feet"),
    ),
)

TICK_MEMORY = Layout(
    "TickMemoryVector",
    "tick_memory",
    "The leg controller's memory between ticks: the swing law's lift-off points and last contacts, then the "
    "contact detector's memory.",
    (
        Field("liftoff", 3 * NUM_LEGS, "where each foot left the ground, world (m)"),
        Field("last_contact", NUM_LEGS, "each leg's contact of the last tick (-1: not yet seen)"),
        Field("detector", DETECTOR_STATE.size(), "DetectorStateVector"),
    ),
)

ESTIMATOR_STATE = Layout(
    "EstimatorStateVector",
    "estimator_state",
    "The state estimator's memory beside its published estimate (a state group of its own): the Kalman filter's "
    "state and covariance, its flags and counts.",
    (
        Field("filter", FILTER_SIZE, "body position, velocity (world) and the four feet (world) (m, m/s)"),
        Field("covariance", FILTER_SIZE * FILTER_SIZE, "of the filter's state, row-major"),
        Field("initialized", 1, "1 once a valid sample has initialised the filter"),
        Field("rejected", 1, "how many samples were rejected as non-finite (a count)"),
    ),
)

MOTOR_EXCHANGE = Layout(
    "MotorExchangeVector",
    "motor_exchange",
    "One CAN exchange with the leg motors, timed on the host's clock (wall-clock measurements of the loop).",
    (
        Field("start", 1, "when the exchange began (s, the host's perf_counter)"),
        Field("duration", 1, "the whole exchange: commands out, replies in (s)"),
        Field("device_time", 1, "of which the in-process emulated motors' own time (s; 0 on a robot)"),
        Field("reply_wait", 1, "of which, after that, waiting for and reading the motors' replies (s)"),
    ),
)

CAN_COUNTERS = Layout(
    "CanCounterVector",
    "can_counters",
    "The motor buses' frame counts since the run began, as CanLegHardware keeps them (every kind of problem the "
    "transport saw; none raises).",
    (
        Field("sent", 1, "command frames that went out (a count)"),
        Field("received", 1, "motors' replies taken in their own exchange (a count)"),
        Field("send_errors", 1, "frames a bus refused to send (a count)"),
        Field("corrupt_frames", 1, "frames of a wrong length, or that do not decode (a count)"),
        Field("implausible_replies", 1, "replies not taken: a position jump beyond the motor's speed (a count)"),
        Field("unknown_ids", 1, "replies from a motor id not on their bus (a count)"),
        Field("missed_replies", 1, "motors that did not answer by their exchange's deadline (a count)"),
        Field("late_replies", 1, "replies read after their deadline, before the next exchange (a count)"),
        Field("dropped_frames", 1, "frames a full peer queue lost (frame sockets; a count)"),
    ),
)

MOTOR_REPLIES = Layout(
    "MotorReplyVector",
    "motor_replies",
    "What CanLegHardware keeps of the motor buses besides the joint encoders and measured torques, updated by "
    "each exchange: what the safety supervisor decides on with them (when each motor last answered, the exchanges "
    "in a row it missed, its replies not taken), and the buses' frame counters.",
    (
        Field("reply_time", NUM_JOINTS, "of each motor's last reply taken (s, the host's clock; -inf: none yet)"),
        Field("reply_deadline", 1, "by when the awaited replies (awaiting) count as in time (s, the host's clock)"),
        Field("missed", NUM_JOINTS, "exchanges in a row each motor did not answer (a count)"),
        Field("implausible", NUM_JOINTS, "replies of each motor not taken: a jump no motor could make (a count)"),
        Field(
            "awaiting",
            NUM_JOINTS,
            "1 for each motor whose reply to the last round's frame is still to be taken (the pipelined exchange's, "
            "taken as the next tick starts; 0 throughout in lock step)",
        ),
        Field("counters", CAN_COUNTERS.size(), "CanCounterVector"),
    ),
)

LAYOUTS: tuple[Layout, ...] = (
    SRB_STATE,
    FILTER_STATE,
    ROBOT_STATE,
    IMU_SAMPLE,
    JOINT_ENCODERS,
    OPERATOR_COMMAND,
    LEG_STATE,
    GAIT_TIMING,
    MPC_PLAN,
    MPC_SOLVE_RECORD,
    MPC_CADENCE,
    MPC_REQUEST,
    MPC_SNAPSHOT,
    PLANNER_LINK,
    DETECTOR_STATE,
    TICK_MEMORY,
    ESTIMATOR_STATE,
    MOTOR_EXCHANGE,
    CAN_COUNTERS,
    MOTOR_REPLIES,
)
