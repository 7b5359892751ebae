"""Type stub of cheetah3.signals, written by cheetah3.signals.write_stubs
from cheetah3.signals.layouts: do not edit by hand."""

import numpy as np

from cheetah3.signals.named_vector import CLASSES as CLASSES
from cheetah3.signals.named_vector import NamedVector as NamedVector


class SrbStateVector(NamedVector):
    """The single rigid body's state of the MPC (Sec. III, eq. 17): what the condensed QP plans on, here and in the compiled core."""

    def orientation(self) -> np.ndarray:
        """Euler angles Theta (roll, pitch, yaw) (rad) (3)"""
    def set_orientation(self, value: np.ndarray | float) -> None: ...
    def com_position(self) -> np.ndarray:
        """the centre of mass p, world (m; the robot state's position is the body origin) (3)"""
    def set_com_position(self, value: np.ndarray | float) -> None: ...
    def angular_velocity(self) -> np.ndarray:
        """omega, world axes (rad/s) (3)"""
    def set_angular_velocity(self, value: np.ndarray | float) -> None: ...
    def linear_velocity(self) -> np.ndarray:
        """pdot, the centre of mass's velocity, world (m/s) (3)"""
    def set_linear_velocity(self, value: np.ndarray | float) -> None: ...
    def gravity(self) -> float:
        """the constant gravity state, -g (m/s^2) (1)"""
    def set_gravity(self, value: float) -> None: ...


class FilterStateVector(NamedVector):
    """The state estimator's Kalman filter state (position and velocity filter): the body and the four feet."""

    def position(self) -> np.ndarray:
        """body origin, world (m) (3)"""
    def set_position(self, value: np.ndarray | float) -> None: ...
    def velocity(self) -> np.ndarray:
        """body origin velocity, world (m/s) (3)"""
    def set_velocity(self, value: np.ndarray | float) -> None: ...
    def feet(self) -> np.ndarray:
        """the four feet, leg by leg, world (m) (12)"""
    def set_feet(self, value: np.ndarray | float) -> None: ...


class RobotStateVector(NamedVector):
    """The robot's state, laid out as Drake's floating-base state: what a plant, a state estimator or the robot's hardware produce, and what every controller system reads."""

    def quaternion(self) -> np.ndarray:
        """body orientation (w, x, y, z), body to world (4)"""
    def set_quaternion(self, value: np.ndarray | float) -> None: ...
    def position(self) -> np.ndarray:
        """body origin in world (m) (3)"""
    def set_position(self, value: np.ndarray | float) -> None: ...
    def joint_positions(self) -> np.ndarray:
        """canonical joint order (rad) (12)"""
    def set_joint_positions(self, value: np.ndarray | float) -> None: ...
    def angular_velocity(self) -> np.ndarray:
        """body angular velocity, world axes (rad/s) (3)"""
    def set_angular_velocity(self, value: np.ndarray | float) -> None: ...
    def linear_velocity(self) -> np.ndarray:
        """body origin velocity, world axes (m/s) (3)"""
    def set_linear_velocity(self, value: np.ndarray | float) -> None: ...
    def joint_velocities(self) -> np.ndarray:
        """canonical joint order (rad/s) (12)"""
    def set_joint_velocities(self, value: np.ndarray | float) -> None: ...


class ImuSampleVector(NamedVector):
    """One IMU sample, as the simulated IMU and the VectorNav driver give it."""

    def quaternion(self) -> np.ndarray:
        """orientation (w, x, y, z), body to world, the IMU's own attitude (4)"""
    def set_quaternion(self, value: np.ndarray | float) -> None: ...
    def angular_velocity(self) -> np.ndarray:
        """body frame (rad/s), the gyroscope (3)"""
    def set_angular_velocity(self, value: np.ndarray | float) -> None: ...
    def specific_force(self) -> np.ndarray:
        """acceleration minus gravity, body frame (m/s^2), the accelerometer (3)"""
    def set_specific_force(self, value: np.ndarray | float) -> None: ...


class JointEncoderVector(NamedVector):
    """The joint encoders' sample."""

    def positions(self) -> np.ndarray:
        """canonical joint order (rad) (12)"""
    def set_positions(self, value: np.ndarray | float) -> None: ...
    def velocities(self) -> np.ndarray:
        """canonical joint order (rad/s) (12)"""
    def set_velocities(self, value: np.ndarray | float) -> None: ...


class OperatorCommandVector(NamedVector):
    """What the operator asks for (Sec. IV-B): the velocity in the body's heading frame, the yaw rate and the body height."""

    def vx(self) -> float:
        """forward speed, body heading frame (m/s) (1)"""
    def set_vx(self, value: float) -> None: ...
    def vy(self) -> float:
        """sideways speed, body heading frame (m/s) (1)"""
    def set_vy(self, value: float) -> None: ...
    def yaw_rate(self) -> float:
        """rad/s (1)"""
    def set_yaw_rate(self, value: float) -> None: ...
    def body_height(self) -> float:
        """of the body origin above the ground (m) (1)"""
    def set_body_height(self, value: float) -> None: ...


class LegStateVector(NamedVector):
    """What the leg controller's tick publishes of each leg (FR, FL, HR, HL): its contact detection on the gait's schedule, and the ground plane."""

    def contact(self) -> np.ndarray:
        """detected contact, 1 or 0 (4)"""
    def set_contact(self, value: np.ndarray | float) -> None: ...
    def phase(self) -> np.ndarray:
        """progress through the scheduled stance or swing, [0, 1] (4)"""
    def set_phase(self, value: np.ndarray | float) -> None: ...
    def scheduled(self) -> np.ndarray:
        """the gait's contact, 1 or 0 (4)"""
    def set_scheduled(self, value: np.ndarray | float) -> None: ...
    def surprise(self) -> np.ndarray:
        """detected - scheduled: +1 a foot down early, -1 late or lifted off early (4)"""
    def set_surprise(self, value: np.ndarray | float) -> None: ...
    def probability(self) -> np.ndarray:
        """the fused contact probability (4)"""
    def set_probability(self, value: np.ndarray | float) -> None: ...
    def ground_plane(self) -> np.ndarray:
        """(a, b, c) of the ground z = a + b x + c y, world (m, -, -) (3)"""
    def set_ground_plane(self, value: np.ndarray | float) -> None: ...


class GaitTimingVector(NamedVector):
    """The active gait's timing, as the gait clock publishes it: from it and the time, every tick's schedule (Sec. II-C). It changes only when the gait does."""

    def cycle_start(self) -> float:
        """when the gait's first cycle began (s) (1)"""
    def set_cycle_start(self, value: float) -> None: ...
    def period(self) -> float:
        """of one gait cycle (s) (1)"""
    def set_period(self, value: float) -> None: ...
    def offsets(self) -> np.ndarray:
        """where each leg's stance begins, fraction of the cycle in [0, 1) (4)"""
    def set_offsets(self, value: np.ndarray | float) -> None: ...
    def duty_factors(self) -> np.ndarray:
        """the part of the cycle each leg stands, [0, 1] (4)"""
    def set_duty_factors(self, value: np.ndarray | float) -> None: ...
    def swing_height(self) -> float:
        """apex of the swing above the lift-off and touchdown line (m) (1)"""
    def set_swing_height(self, value: float) -> None: ...
    def horizontal_fraction(self) -> float:
        """the part of the swing in which the foot covers its horizontal travel (1)"""
    def set_horizontal_fraction(self, value: float) -> None: ...
    def mpc_step(self) -> float:
        """the MPC's step for this gait (s) (1)"""
    def set_mpc_step(self, value: float) -> None: ...
    def foothold_offsets(self) -> np.ndarray:
        """(x, y) per leg added to the nominal footholds, body frame (m) (8)"""
    def set_foothold_offsets(self, value: np.ndarray | float) -> None: ...
    def mpc_steps(self) -> float:
        """the steps the MPC plans over for this gait: its horizon, at most the layouts' (1)"""
    def set_mpc_steps(self, value: float) -> None: ...


class MpcPlanVector(NamedVector):
    """The MPC's published plan: the ground reaction forces of its k steps and the footholds it planned with, stamped with the time of the state it was planned from and its step; from that time on, step j's forces apply over [time + j step, time + (j + 1) step)."""

    def forces(self) -> np.ndarray:
        """per step and foot, world-frame forces of the ground on the robot (N) (12 per MPC step)"""
    def set_forces(self, value: np.ndarray | float) -> None: ...
    def footholds(self) -> np.ndarray:
        """per foot, the next touchdown, world frame, foot-sphere centre (m) (12)"""
    def set_footholds(self, value: np.ndarray | float) -> None: ...
    def time(self) -> float:
        """when the state it was planned from was sampled (s; -inf before the first plan) (1)"""
    def set_time(self, value: float) -> None: ...
    def step(self) -> float:
        """the length of each of its steps (s) (1)"""
    def set_step(self, value: float) -> None: ...
    def heading(self) -> float:
        """the held heading at `time` (rad): the commanded yaw rate's integral, from which the next plan's continues (NaN: none, the next starts from the measured yaw) (1)"""
    def set_heading(self, value: float) -> None: ...
    def heading_error(self) -> float:
        """the held heading less the measured yaw at `time`, low-passed across plans (rad), from which the next plan's filter continues (NaN: none, the next starts from its unfiltered error) (1)"""
    def set_heading_error(self, value: float) -> None: ...


class MpcSolveRecordVector(NamedVector):
    """The MPC's last update, for logs and statistics. `solve_time` and `update_time` are wall-clock measurements (the only entries of a run that depend on the machine: nothing reads them back into the run)."""

    def updates(self) -> float:
        """how many plans have been made (a count) (1)"""
    def set_updates(self, value: float) -> None: ...
    def time(self) -> float:
        """of the last update (s) (1)"""
    def set_time(self, value: float) -> None: ...
    def solve_time(self) -> float:
        """the planner's model, condensing and solve (s of wall time) (1)"""
    def set_solve_time(self, value: float) -> None: ...
    def status(self) -> float:
        """SolveStatus code of the last update (1)"""
    def set_status(self, value: float) -> None: ...
    def num_variables(self) -> float:
        """decision variables of its QP (3 per stance foot-step) (1)"""
    def set_num_variables(self, value: float) -> None: ...
    def update_time(self) -> float:
        """the whole update, its inputs' evaluation included (s of wall time) (1)"""
    def set_update_time(self, value: float) -> None: ...
    def failures(self) -> float:
        """how many updates have failed to solve (a count) (1)"""
    def set_failures(self, value: float) -> None: ...
    def non_finite(self) -> float:
        """how many updates found a non-finite input and kept the last plan (a count) (1)"""
    def set_non_finite(self, value: float) -> None: ...
    def max_solve_time(self) -> float:
        """the longest solve_time so far (s of wall time) (1)"""
    def set_max_solve_time(self, value: float) -> None: ...


class MpcCadenceVector(NamedVector):
    """The MPC's private bookkeeping of when the next plan is due."""

    def surprise(self) -> np.ndarray:
        """the contact surprises the last plan was made with (4)"""
    def set_surprise(self, value: np.ndarray | float) -> None: ...
    def regular_time(self) -> float:
        """time of the last regular (gait-aligned) plan (s; -inf: due at once) (1)"""
    def set_regular_time(self, value: float) -> None: ...


class MpcRequestVector(NamedVector):
    """What one MPC update plans from, sampled at one instant: the robot's state, the reference, the contact schedule and the footholds of that instant, and the plan in use then (its warm start). A planner that runs beside the control loop (cheetah3.mpc.planner_process) gets it whole and needs nothing else."""

    def time(self) -> float:
        """when it was sampled (s): the plan's stamp (1)"""
    def set_time(self, value: float) -> None: ...
    def step(self) -> float:
        """the MPC step to plan with (s) (1)"""
    def set_step(self, value: float) -> None: ...
    def steps(self) -> float:
        """how many of the steps to plan over (the gait's horizon); the later ones plan no forces (1)"""
    def set_steps(self, value: float) -> None: ...
    def robot_state(self) -> np.ndarray:
        """RobotStateVector of that instant (37)"""
    def set_robot_state(self, value: np.ndarray | float) -> None: ...
    def reference(self) -> np.ndarray:
        """per step, the reference single-rigid-body state (13 per MPC step)"""
    def set_reference(self, value: np.ndarray | float) -> None: ...
    def contact_schedule(self) -> np.ndarray:
        """per step, 1 where a foot is planned in stance (4 per MPC step)"""
    def set_contact_schedule(self, value: np.ndarray | float) -> None: ...
    def footholds(self) -> np.ndarray:
        """per foot, the next touchdown, world frame (m) (12)"""
    def set_footholds(self, value: np.ndarray | float) -> None: ...
    def previous_forces(self) -> np.ndarray:
        """per step and foot, the forces of the plan in use (N) (12 per MPC step)"""
    def set_previous_forces(self, value: np.ndarray | float) -> None: ...
    def previous_time(self) -> float:
        """the plan in use's stamp (s; -inf: none, plan cold) (1)"""
    def set_previous_time(self, value: float) -> None: ...
    def previous_step(self) -> float:
        """the plan in use's step (s) (1)"""
    def set_previous_step(self, value: float) -> None: ...
    def heading(self) -> float:
        """the held heading at `time` (rad; ReferenceTrajectory's heading) (1)"""
    def set_heading(self, value: float) -> None: ...
    def heading_error(self) -> float:
        """the low-passed heading error at `time` (rad; ReferenceTrajectory's heading_error) (1)"""
    def set_heading_error(self, value: float) -> None: ...


class MpcSnapshotVector(NamedVector):
    """The MPC's inputs at one instant, before its reference and footholds are made from them: what the loop sends a planner beside it (AsynchronousMpc), which makes the reference (ReferenceTrajectory), the footholds (FootstepPlanner) and then the MpcRequestVector itself, so that the loop's tick does none of it."""

    def time(self) -> float:
        """when it was sampled (s): the plan's stamp (1)"""
    def set_time(self, value: float) -> None: ...
    def step(self) -> float:
        """the MPC step to plan with (s) (1)"""
    def set_step(self, value: float) -> None: ...
    def robot_state(self) -> np.ndarray:
        """RobotStateVector of that instant (37)"""
    def set_robot_state(self, value: np.ndarray | float) -> None: ...
    def command(self) -> np.ndarray:
        """OperatorCommandVector of that instant (4)"""
    def set_command(self, value: np.ndarray | float) -> None: ...
    def gait_timing(self) -> np.ndarray:
        """GaitTimingVector of that instant (22)"""
    def set_gait_timing(self, value: np.ndarray | float) -> None: ...
    def leg_state(self) -> np.ndarray:
        """LegStateVector of that instant (its ground plane) (23)"""
    def set_leg_state(self, value: np.ndarray | float) -> None: ...
    def contact_schedule(self) -> np.ndarray:
        """per step, 1 where a foot is planned in stance (4 per MPC step)"""
    def set_contact_schedule(self, value: np.ndarray | float) -> None: ...
    def previous_forces(self) -> np.ndarray:
        """per step and foot, the forces of the plan in use (N) (12 per MPC step)"""
    def set_previous_forces(self, value: np.ndarray | float) -> None: ...
    def previous_time(self) -> float:
        """the plan in use's stamp (s; -inf: none, plan cold) (1)"""
    def set_previous_time(self, value: float) -> None: ...
    def previous_step(self) -> float:
        """the plan in use's step (s) (1)"""
    def set_previous_step(self, value: float) -> None: ...
    def previous_heading(self) -> float:
        """the plan in use's heading (rad; NaN: none) (1)"""
    def set_previous_heading(self, value: float) -> None: ...
    def previous_heading_error(self) -> float:
        """the plan in use's heading_error (rad; NaN: none) (1)"""
    def set_previous_heading_error(self, value: float) -> None: ...


class PlannerLinkVector(NamedVector):
    """The link between the control loop and an MPC planner beside it (AsynchronousMpc): the plans asked for and delivered, and the fault that ends the run when the planner stops answering. Latencies are wall-clock measurements on a robot."""

    def requested(self) -> float:
        """plans asked for (a count) (1)"""
    def set_requested(self, value: float) -> None: ...
    def delivered(self) -> float:
        """plans that arrived and were put in use (a count) (1)"""
    def set_delivered(self, value: float) -> None: ...
    def late(self) -> float:
        """of those, the ones that arrived after their own first step had ended (a count) (1)"""
    def set_late(self, value: float) -> None: ...
    def dropped(self) -> float:
        """plans never used: skipped by the planner for a newer request, or overtaken (a count) (1)"""
    def set_dropped(self, value: float) -> None: ...
    def last_latency(self) -> float:
        """the last delivered plan's arrival minus its stamp (s) (1)"""
    def set_last_latency(self, value: float) -> None: ...
    def max_latency(self) -> float:
        """the longest of those (s) (1)"""
    def set_max_latency(self, value: float) -> None: ...
    def oldest_pending(self) -> float:
        """the stamp of the oldest plan asked for and not yet arrived (s; NaN: none) (1)"""
    def set_oldest_pending(self, value: float) -> None: ...
    def fault(self) -> float:
        """PlannerFault code: 0 none, 1 the planner stopped (its process ended), 2 no plan within a horizon (1)"""
    def set_fault(self, value: float) -> None: ...


class DetectorStateVector(NamedVector):
    """The contact detector's memory."""

    def contact(self) -> np.ndarray:
        """the decisions, 1 or 0 (4)"""
    def set_contact(self, value: np.ndarray | float) -> None: ...
    def probability(self) -> np.ndarray:
        """the fused contact probabilities (4)"""
    def set_probability(self, value: np.ndarray | float) -> None: ...
    def scheduled(self) -> np.ndarray:
        """the schedule's contact the decisions were made on (4)"""
    def set_scheduled(self, value: np.ndarray | float) -> None: ...
    def stood(self) -> np.ndarray:
        """where each foot last stood, loaded and still, world (m) (12)"""
    def set_stood(self, value: np.ndarray | float) -> None: ...
    def plane(self) -> np.ndarray:
        """the ground plane (a, b, c) through them (3)"""
    def set_plane(self, value: np.ndarray | float) -> None: ...
    def velocity(self) -> np.ndarray:
        """the last joint velocities (rad/s) (12)"""
    def set_velocity(self, value: np.ndarray | float) -> None: ...
    def acceleration(self) -> np.ndarray:
        """the filtered joint accelerations (rad/s^2) (12)"""
    def set_acceleration(self, value: np.ndarray | float) -> None: ...
    def initialized(self) -> float:
        """1 once the first tick has latched the feet (1)"""
    def set_initialized(self, value: float) -> None: ...


class TickMemoryVector(NamedVector):
    """The leg controller's memory between ticks: the swing law's lift-off points and last contacts, then the contact detector's memory."""

    def liftoff(self) -> np.ndarray:
        """where each foot left the ground, world (m) (12)"""
    def set_liftoff(self, value: np.ndarray | float) -> None: ...
    def last_contact(self) -> np.ndarray:
        """each leg's contact of the last tick (-1: not yet seen) (4)"""
    def set_last_contact(self, value: np.ndarray | float) -> None: ...
    def detector(self) -> np.ndarray:
        """DetectorStateVector (52)"""
    def set_detector(self, value: np.ndarray | float) -> None: ...


class EstimatorStateVector(NamedVector):
    """The state estimator's memory beside its published estimate (a state group of its own): the Kalman filter's state and covariance, its flags and counts."""

    def filter(self) -> np.ndarray:
        """body position, velocity (world) and the four feet (world) (m, m/s) (18)"""
    def set_filter(self, value: np.ndarray | float) -> None: ...
    def covariance(self) -> np.ndarray:
        """of the filter's state, row-major (324)"""
    def set_covariance(self, value: np.ndarray | float) -> None: ...
    def initialized(self) -> float:
        """1 once a valid sample has initialised the filter (1)"""
    def set_initialized(self, value: float) -> None: ...
    def rejected(self) -> float:
        """how many samples were rejected as non-finite (a count) (1)"""
    def set_rejected(self, value: float) -> None: ...


class MotorExchangeVector(NamedVector):
    """One CAN exchange with the leg motors, timed on the host's clock (wall-clock measurements of the loop)."""

    def start(self) -> float:
        """when the exchange began (s, the host's perf_counter) (1)"""
    def set_start(self, value: float) -> None: ...
    def duration(self) -> float:
        """the whole exchange: commands out, replies in (s) (1)"""
    def set_duration(self, value: float) -> None: ...
    def device_time(self) -> float:
        """of which the in-process emulated motors' own time (s; 0 on a robot) (1)"""
    def set_device_time(self, value: float) -> None: ...
    def reply_wait(self) -> float:
        """of which, after that, waiting for and reading the motors' replies (s) (1)"""
    def set_reply_wait(self, value: float) -> None: ...


class CanCounterVector(NamedVector):
    """The motor buses' frame counts since the run began, as CanLegHardware keeps them (every kind of problem the transport saw; none raises)."""

    def sent(self) -> float:
        """command frames that went out (a count) (1)"""
    def set_sent(self, value: float) -> None: ...
    def received(self) -> float:
        """motors' replies taken in their own exchange (a count) (1)"""
    def set_received(self, value: float) -> None: ...
    def send_errors(self) -> float:
        """frames a bus refused to send (a count) (1)"""
    def set_send_errors(self, value: float) -> None: ...
    def corrupt_frames(self) -> float:
        """frames of a wrong length, or that do not decode (a count) (1)"""
    def set_corrupt_frames(self, value: float) -> None: ...
    def implausible_replies(self) -> float:
        """replies not taken: a position jump beyond the motor's speed (a count) (1)"""
    def set_implausible_replies(self, value: float) -> None: ...
    def unknown_ids(self) -> float:
        """replies from a motor id not on their bus (a count) (1)"""
    def set_unknown_ids(self, value: float) -> None: ...
    def missed_replies(self) -> float:
        """motors that did not answer by their exchange's deadline (a count) (1)"""
    def set_missed_replies(self, value: float) -> None: ...
    def late_replies(self) -> float:
        """replies read after their deadline, before the next exchange (a count) (1)"""
    def set_late_replies(self, value: float) -> None: ...
    def dropped_frames(self) -> float:
        """frames a full peer queue lost (frame sockets; a count) (1)"""
    def set_dropped_frames(self, value: float) -> None: ...


class MotorReplyVector(NamedVector):
    """What CanLegHardware keeps of the motor buses besides the joint encoders and measured torques, updated by each exchange: what the safety supervisor decides on with them (when each motor last answered, the exchanges in a row it missed, its replies not taken), and the buses' frame counters."""

    def reply_time(self) -> np.ndarray:
        """of each motor's last reply taken (s, the host's clock; -inf: none yet) (12)"""
    def set_reply_time(self, value: np.ndarray | float) -> None: ...
    def reply_deadline(self) -> float:
        """by when the awaited replies (awaiting) count as in time (s, the host's clock) (1)"""
    def set_reply_deadline(self, value: float) -> None: ...
    def missed(self) -> np.ndarray:
        """exchanges in a row each motor did not answer (a count) (12)"""
    def set_missed(self, value: np.ndarray | float) -> None: ...
    def implausible(self) -> np.ndarray:
        """replies of each motor not taken: a jump no motor could make (a count) (12)"""
    def set_implausible(self, value: np.ndarray | float) -> None: ...
    def awaiting(self) -> np.ndarray:
        """1 for each motor whose reply to the last round's frame is still to be taken (the pipelined exchange's, taken as the next tick starts; 0 throughout in lock step) (12)"""
    def set_awaiting(self, value: np.ndarray | float) -> None: ...
    def counters(self) -> np.ndarray:
        """CanCounterVector (9)"""
    def set_counters(self, value: np.ndarray | float) -> None: ...

__all__ = ["NamedVector", "SrbStateVector", "FilterStateVector", "RobotStateVector", "ImuSampleVector", "JointEncoderVector", "OperatorCommandVector", "LegStateVector", "GaitTimingVector", "MpcPlanVector", "MpcSolveRecordVector", "MpcCadenceVector", "MpcRequestVector", "MpcSnapshotVector", "PlannerLinkVector", "DetectorStateVector", "TickMemoryVector", "EstimatorStateVector", "MotorExchangeVector", "CanCounterVector", "MotorReplyVector"]
