"""The safety supervisor between the controller and the motors: every motor
command passes through it, and on any fault it damps the joints and then
takes the motors out of motor mode.

States: DISABLED -> ENABLING (zero-gain frames that hold the measured
position, so that the motors' stored command is harmless) -> RUNNING (the
controller's commands, limited) -> DAMPING (kp = 0, kd = damping_kd, no
feed-forward, for damping_duration) -> STOPPED (exit motor mode).

Checks while running: e-stop, body roll or pitch beyond max_tilt, a motor
that missed max_missed_replies exchanges in a row (a missing or stopped
motor, or a bus that cannot send),
non-finite commands or measurements. Limits applied while running: joint
torque (feed-forward and the torque the motor's PD will add, predicted from
the last reply), velocity setpoints, soft stops near the position limits
(which give way to a command that pushes the joint back inside harder).
"""

import dataclasses
import enum
import logging

import numpy as np

from cheetah3 import _core
from cheetah3.config_fields import JOINT_DAMPING, JOINT_STIFFNESS, setting, validate
from cheetah3.hardware.motor_protocol import ENTER_MOTOR_MODE, EXIT_MOTOR_MODE
from cheetah3.robot.robot_description import JOINT_NAMES, NUM_JOINTS, RobotDescription

LOGGER = logging.getLogger("cheetah3.safety")
# how far outside its range a joint may read before motor mode (rad): a
# robot folded against its stops reads a little past them
START_MARGIN = 0.3
# the core's first_command_fault codes
_STALE_MOTOR, _TILT, _NON_FINITE_MEASUREMENT, _NON_FINITE_COMMAND = 1, 2, 3, 4


class SupervisorState(enum.Enum):
    DISABLED = "disabled"
    ENABLING = "enabling"
    RUNNING = "running"
    DAMPING = "damping"
    STOPPED = "stopped"


# velocity setpoints or gains of zero, shared by the torque-only commands (read-only)
_NO_GAINS = np.zeros(NUM_JOINTS)
_NO_GAINS.flags.writeable = False
# a tuple: its membership test compares identities first, where a set hashes the enum in Python
_STOPPING = (SupervisorState.DAMPING, SupervisorState.STOPPED)


@dataclasses.dataclass(kw_only=True)
class SafetyLimits:
    """Joint limits (12 each, canonical order, from the robot's model:
    `from_model`) and fault thresholds, validated where they are made (a
    ValueError naming the field)."""

    torque: np.ndarray  # N m, positive
    position_lower: np.ndarray  # rad
    position_upper: np.ndarray  # rad, above position_lower
    velocity: np.ndarray  # rad/s, positive
    soft_stop_margin: float = setting(0.05, unit="rad", minimum=0.0)  # inside the position limits
    soft_stop_kp: float = setting(100.0, unit="N m/rad", dimension=JOINT_STIFFNESS, minimum=0.0)  # pushing back
    soft_stop_kd: float = setting(2.0, unit="N m s/rad", dimension=JOINT_DAMPING, minimum=0.0)
    max_tilt: float = setting(0.7, unit="rad", above=0.0, maximum=3.15)  # of roll or pitch
    max_missed_replies: int = setting(10, minimum=1)  # consecutive exchanges without a reply
    damping_kd: float = setting(3.0, unit="N m s/rad", dimension=JOINT_DAMPING, above=0.0)  # while damping
    damping_duration: float = setting(1.0, unit="s", minimum=0.0)  # of damping before exiting motor mode

    def __post_init__(self) -> None:
        for name in ("torque", "position_lower", "position_upper", "velocity"):
            setattr(self, name, np.array(getattr(self, name), dtype=float))
        validate(self, "safety_limits")

    def check(self) -> None:
        """The joint arrays: 12 finite values each, positive torque and
        velocity limits, each lower position limit below its upper one."""
        for name in ("torque", "position_lower", "position_upper", "velocity"):
            value = getattr(self, name)
            if value.shape != (NUM_JOINTS,) or not np.all(np.isfinite(value)):
                raise ValueError(f"{name}: needs {NUM_JOINTS} finite values, got {value.tolist()}")
        for name in ("torque", "velocity"):
            if np.any(getattr(self, name) <= 0):
                raise ValueError(f"{name}: must be positive for every joint, got {getattr(self, name).tolist()}")
        if np.any(self.position_lower >= self.position_upper):
            joint = JOINT_NAMES[int(np.argmax(self.position_lower >= self.position_upper))]
            raise ValueError(f"position_lower: must lie below position_upper (joint {joint})")

    @classmethod
    def from_model(cls, description: RobotDescription, **overrides) -> "SafetyLimits":
        joints = {
            "torque": description.effort_limits,
            "position_lower": description.joint_lower_limits,
            "position_upper": description.joint_upper_limits,
            "velocity": description.velocity_limits,
        }
        return cls(**(joints | overrides))


@dataclasses.dataclass
class JointCommands:
    """What the controller asks of the 12 joints: position and velocity
    setpoints, PD gains and feed-forward torque (canonical order)."""

    position: np.ndarray
    velocity: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    torque: np.ndarray

    @classmethod
    def torque_only(cls, torque: np.ndarray, position: np.ndarray) -> "JointCommands":
        """No stiffness, damping or velocity setpoint (one read-only array of
        zeros for the three: the command of every locomotion tick)."""
        return cls(np.asarray(position, float), _NO_GAINS, _NO_GAINS, _NO_GAINS, np.asarray(torque, float))


@dataclasses.dataclass
class JointMeasurements:
    """Last replies: position, velocity, torque, the time of each motor's last
    reply (s), how many exchanges in a row each motor has missed, and how
    many of its replies were implausible (a jump no motor could make: not
    taken)."""

    position: np.ndarray
    velocity: np.ndarray
    torque: np.ndarray
    reply_time: np.ndarray
    missed: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(NUM_JOINTS, dtype=int))
    implausible: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(NUM_JOINTS, dtype=np.int64))

    def known_positions(self) -> np.ndarray:
        """The positions, 0 where a motor has not answered (not finite)."""
        return np.where(np.isfinite(self.position), self.position, 0.0)


@dataclasses.dataclass(frozen=True)
class SupervisorStatus:
    """The supervisor's state between ticks (kept in a Drake context, by
    CanLegHardware): its state, the fault that stopped it (the first one;
    None for none or an orderly stop), when the damping began (s), and
    whether the enable sequence was asked for. Immutable: every change is a
    new status."""

    state: SupervisorState = SupervisorState.DISABLED
    fault: str | None = None
    damping_since: float = 0.0
    enable_requested: bool = False

    def __deepcopy__(self, memo) -> "SupervisorStatus":
        return self  # immutable: a Drake context's copy can share it

    @property
    def stopping(self) -> bool:
        """Damping, or stopped."""
        return self.state in _STOPPING


@dataclasses.dataclass
class SupervisorOutput:
    """The commands to send (joint side, every joint), or one special frame
    (bytes) for every motor instead, and the supervisor's status after the
    tick."""

    commands: JointCommands
    special: bytes | None
    status: SupervisorStatus

    @property
    def state(self) -> SupervisorState:
        return self.status.state

    @property
    def fault(self) -> str | None:
        return self.status.fault


class SafetySupervisor:
    """See the module docstring. A function of its limits: each call takes
    the status of the tick before and returns the new one (which the caller
    keeps, in a Drake context). `request_enable(status)`, then `step()` once
    per control tick."""

    def __init__(self, limits: SafetyLimits):
        self.limits = limits
        self._limiter = _core.JointCommandLimiter(
            limits.torque,
            limits.position_lower,
            limits.position_upper,
            limits.velocity,
            limits.soft_stop_margin,
            limits.soft_stop_kp,
            limits.soft_stop_kd,
        )

    @property
    def limiter(self) -> "_core.JointCommandLimiter":
        """The core's limits on the commands (its running checks' and
        limit's), for a caller that runs the running tick in one call of the
        core (CanLegHardware's pipelined round)."""
        return self._limiter

    @staticmethod
    def request_enable(status: SupervisorStatus) -> SupervisorStatus:
        if status.state == SupervisorState.DISABLED:
            return dataclasses.replace(status, enable_requested=True)
        return status

    def trip(self, status: SupervisorStatus, reason: str, now: float) -> SupervisorStatus:
        """DAMPING for the fault `reason` (first fault wins), logging one line."""
        if status.stopping:
            return status
        LOGGER.error("safety fault: %s; damping the joints, then leaving motor mode", reason)
        return self._begin_damping(dataclasses.replace(status, fault=reason), now)

    def stop(self, status: SupervisorStatus, reason: str, now: float) -> SupervisorStatus:
        """The orderly end (no fault): the same damped stop as a fault's,
        logged as information."""
        if status.stopping:
            return status
        LOGGER.info("%s: damping the joints, then leaving motor mode", reason)
        return self._begin_damping(status, now)

    @staticmethod
    def _begin_damping(status: SupervisorStatus, now: float) -> SupervisorStatus:
        if status.state in (SupervisorState.DISABLED, SupervisorState.ENABLING):
            return dataclasses.replace(status, state=SupervisorState.STOPPED)
        return dataclasses.replace(status, state=SupervisorState.DAMPING, damping_since=now)

    def step(
        self,
        status: SupervisorStatus,
        now: float,
        desired: JointCommands,
        measured: JointMeasurements,
        roll_pitch: tuple[float, float] = (0.0, 0.0),
        estop: bool = False,
    ) -> SupervisorOutput:
        """The commands to send this tick, and the status after it."""
        if status.state is SupervisorState.RUNNING:
            # the checks and the limit in one call of the core (every tick of a run)
            limited = self._check_and_limit(status, now, desired, measured, roll_pitch, estop)
            if isinstance(limited, SupervisorStatus):
                status = limited  # tripped: damping from this tick
            else:
                return SupervisorOutput(JointCommands(*limited), None, status)
        else:
            status = self._check(status, now, desired, measured, roll_pitch, estop)
        special: bytes | None = None
        state = status.state
        if state == SupervisorState.DISABLED:
            if status.enable_requested and self._all_fresh(now, measured):
                misread = self._misread_joint(measured)
                if misread is None:
                    status = dataclasses.replace(status, state=SupervisorState.ENABLING)
                else:
                    status = self.trip(status, misread, now)
            commands = self._hold(measured)
        elif state == SupervisorState.ENABLING:
            special = ENTER_MOTOR_MODE
            commands = self._hold(measured)
            status = dataclasses.replace(status, state=SupervisorState.RUNNING)
        elif state == SupervisorState.DAMPING:  # (RUNNING returned above, or tripped into DAMPING)
            commands = self._hold(measured, kd=self.limits.damping_kd)
            if now - status.damping_since >= self.limits.damping_duration:
                status = dataclasses.replace(status, state=SupervisorState.STOPPED)
                special = EXIT_MOTOR_MODE
        else:
            commands = self._hold(measured)
            special = EXIT_MOTOR_MODE
        return SupervisorOutput(commands, special, status)

    def running_frames(
        self, status: SupervisorStatus, desired: JointCommands, measured: JointMeasurements, quaternion, packer
    ) -> bytes | None:
        """A running supervisor's tick when nothing faults, in one call of
        the core: step's checks (the tilt of the IMU's orientation
        `quaternion`, w x y z, as _core.imu_roll_pitch reads it) and its
        limited command, packed by `packer` (the transport's
        CommandFramePacker): 8 bytes per joint, the status unchanged. None
        when the supervisor is not running or a check faults: `step` then
        trips it, naming the fault. The e-stop is the caller's to check."""
        if status.state is not SupervisorState.RUNNING or np.count_nonzero(measured.implausible):
            return None
        return self._limiter.check_limit_and_pack(packer, *self._check_arguments(desired, measured, quaternion))

    def _misread_joint(self, measured: JointMeasurements) -> str | None:
        """Before motor mode: a joint read far outside its range (beyond
        START_MARGIN) is a motor whose direction or offset does not match
        the robot (a mirrored knee reads on the wrong side of zero); enabling
        would drive it the wrong way."""
        limits = self.limits
        outside = (measured.position < limits.position_lower - START_MARGIN) | (
            measured.position > limits.position_upper + START_MARGIN
        )
        if not outside.any():
            return None
        j = int(np.flatnonzero(outside)[0])
        return (
            f"{JOINT_NAMES[j]} reads {measured.position[j]:+.2f} rad, outside its range "
            f"[{limits.position_lower[j]:+.2f}, {limits.position_upper[j]:+.2f}]: check its motor's direction and "
            "offset (hardware.directions, hardware.offsets); not enabling"
        )

    def _all_fresh(self, now: float, measured: JointMeasurements) -> bool:
        return bool(np.all(np.isfinite(measured.reply_time)) and np.all(measured.missed == 0))

    def _check(self, status, now, desired, measured, roll_pitch, estop) -> SupervisorStatus:
        if status.state in _STOPPING:
            return status
        if estop:
            return self.trip(status, "e-stop pressed", now)
        if status.state == SupervisorState.DISABLED:
            return status
        if np.count_nonzero(measured.implausible):  # a C call: ndarray.any() costs microseconds more
            return self._trip_implausible(status, now, measured)
        fault = _core.first_command_fault(*self._check_arguments(desired, measured, *roll_pitch))
        return self._trip_for(fault, status, now, measured, roll_pitch)

    def _check_arguments(self, desired: JointCommands, measured: JointMeasurements, *tilt) -> tuple:
        """The core's command checks' arguments (first_command_fault's, and
        JointCommandLimiter.check_and_limit's and check_limit_and_pack's
        after its packer), in their order; `tilt`: roll and pitch, or the
        IMU's orientation quaternion (check_limit_and_pack's)."""
        limits, d = self.limits, desired
        return (
            measured.missed,
            limits.max_missed_replies,
            *tilt,
            limits.max_tilt,
            measured.position,
            measured.velocity,
            d.position,
            d.velocity,
            d.kp,
            d.kd,
            d.torque,
        )

    def _check_and_limit(self, status, now, desired, measured, roll_pitch, estop):
        """RUNNING's tick: _check's checks, in its order, and when none
        faults the command limited (the 5 arrays of JointCommands), in one
        call of the core; or the status tripped by the first fault."""
        if estop:
            return self.trip(status, "e-stop pressed", now)
        if np.count_nonzero(measured.implausible):
            return self._trip_implausible(status, now, measured)
        limited = self._limiter.check_and_limit(*self._check_arguments(desired, measured, *roll_pitch))
        if isinstance(limited, int):
            return self._trip_for(limited, status, now, measured, roll_pitch)
        return limited

    def _trip_implausible(self, status, now, measured) -> SupervisorStatus:
        joints = ", ".join(JOINT_NAMES[j] for j in np.flatnonzero(measured.implausible)[:4])
        return self.trip(
            status, f"implausible reply from {joints}: a position jump beyond the motor's speed (not acted on)", now
        )

    def _trip_for(self, fault: int, status, now, measured, roll_pitch) -> SupervisorStatus:
        """The status tripped by the core's fault code `fault` (0: none, the status as it is)."""
        limits = self.limits
        if fault == _STALE_MOTOR:
            stale = np.nonzero(measured.missed >= limits.max_missed_replies)[0]
            missed = ", ".join(f"{JOINT_NAMES[j]} ({measured.missed[j]} missed)" for j in stale[:4])
            return self.trip(status, f"no reply from {len(stale)} motor(s): {missed}", now)
        elif fault == _TILT:
            return self.trip(
                status,
                f"body tilted to roll {np.degrees(roll_pitch[0]):.0f} deg, pitch {np.degrees(roll_pitch[1]):.0f} deg "
                f"(limit {np.degrees(limits.max_tilt):.0f} deg)",
                now,
            )
        elif fault == _NON_FINITE_MEASUREMENT:
            return self.trip(status, "non-finite joint measurement", now)
        elif fault == _NON_FINITE_COMMAND:
            return self.trip(status, "non-finite command from the controller", now)
        return status

    def _hold(self, measured: JointMeasurements, kd: float = 0.0) -> JointCommands:
        """Frames at the measured position with no stiffness and damping kd
        (zero: no torque)."""
        zeros = np.zeros(NUM_JOINTS)
        return JointCommands(measured.known_positions(), zeros, zeros, np.full(NUM_JOINTS, kd), zeros)

    def _limit(self, desired: JointCommands, measured: JointMeasurements) -> JointCommands:
        """The command within the limits (the core's JointCommandLimiter:
        velocity setpoints, gains, the torque with the motor's PD, the soft
        stops)."""
        d = desired
        return JointCommands(
            *self._limiter.limit(d.position, d.velocity, d.kp, d.kd, d.torque, measured.position, measured.velocity)
        )
