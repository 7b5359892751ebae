"""The operator's modes on a robot: the state machine, in front of the safety
supervisor, that takes the robot from lying on the ground to walking and
back, as an operator does on a first stand-up.

    PASSIVE -> STAND_UP -> LOCOMOTION -> LIE_DOWN -> PASSIVE -> ...
    STAND_UP -> LIE_DOWN;  LIE_DOWN -> STAND_UP;  any -> DAMPED_STOP (the end)
    (LOCOMOTION only once the stand-up has finished)

PASSIVE      no stiffness, no damping, no torque: the legs are limp.
STAND_UP     the joints move from where they were when it began to the
             standing posture along a smooth step (5th order: zero speed and
             acceleration at both ends) over `stand_up_duration`, held by the
             motors' own PD (kp, kd in the CAN frame), then hold it.
LOCOMOTION   the controller's joint torques (the convex MPC and leg control).
LIE_DOWN     the same interpolation to the lying posture (feet under the
             hips, knees folded to `fold_margin` inside their limit), then
             PASSIVE.
DAMPED_STOP  the supervisor's damped stop, then out of motor mode; nothing
             leaves it.

A request the machine cannot take now (locomotion from passive, say) is
refused with one log line and changes nothing. Requests are OperatorMode
values (cheetah3.operator_mode), as an abstract input port carries them.
"""

import dataclasses
import logging

import numpy as np

from cheetah3.config_fields import JOINT_DAMPING, JOINT_STIFFNESS, TIME, setting
from cheetah3.hardware.safety_supervisor import JointCommands, JointMeasurements
from cheetah3.operator_mode import OperatorMode
from cheetah3.robot.robot_description import NUM_JOINTS, RobotDescription

LOGGER = logging.getLogger("cheetah3.modes")

_ALLOWED = {
    OperatorMode.PASSIVE: {OperatorMode.STAND_UP},
    OperatorMode.STAND_UP: {OperatorMode.LOCOMOTION, OperatorMode.LIE_DOWN},
    OperatorMode.LOCOMOTION: {OperatorMode.LIE_DOWN},
    OperatorMode.LIE_DOWN: {OperatorMode.STAND_UP, OperatorMode.PASSIVE},
    OperatorMode.DAMPED_STOP: set(),
}


@dataclasses.dataclass
class OperatorModeConfig:
    """Gains (per joint of a leg: abad, hip, knee) of the motors' PD while
    standing up and lying down, the interpolations' duration (s), the body
    height stood up to (m; None: the robot's standing height), and how far inside the knee's limit the lying
    posture folds it (rad)."""

    kp: list[float] = setting(
        default_factory=lambda: [300.0, 300.0, 300.0],
        unit="N m/rad",
        dimension=JOINT_STIFFNESS,
        length=3,
        minimum=0.0,
    )
    kd: list[float] = setting(
        default_factory=lambda: [6.0, 6.0, 6.0], unit="N m s/rad", dimension=JOINT_DAMPING, length=3, minimum=0.0
    )
    stand_up_duration: float = setting(1.5, unit="s", dimension=TIME, above=0.0)
    body_height: float | None = setting(None, unit="m", above=0.0, optional=True)
    fold_margin: float = setting(0.1, unit="rad", minimum=0.0)


def lying_posture(description: RobotDescription, fold_margin: float = 0.1) -> tuple[np.ndarray, float]:
    """The folded posture: (12,) joint positions that put each foot under
    its hip with the knee `fold_margin` inside its upper limit, and the
    height of the body origin (m) with the feet then on the ground."""
    # how far each knee can fold: to its upper limit where it bends behind
    # the foot, to its lower where it bends in front
    fold = np.where(
        description.knee_directions > 0, description.joint_upper_limits[2::3], -description.joint_lower_limits[2::3]
    )
    knee = float(np.min(fold)) - fold_margin
    height = description.leg_reach(knee) + description.foot_radius
    return description.standing_joint_positions(height), height


def smooth_step(s: float) -> float:
    """10 s^3 - 15 s^4 + 6 s^5 on [0, 1], clamped: from 0 to 1 with zero
    first and second derivatives at both ends."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


@dataclasses.dataclass(frozen=True)
class ModeState:
    """The operator modes' state between ticks (kept in a Drake context, by
    CanLegHardware): the mode, where its interpolation began (joint
    positions, a tuple; None until its first tick), when it began (s), and
    whether the interpolation has reached its target. Immutable."""

    mode: OperatorMode
    start_positions: tuple[float, ...] | None = None
    since: float = 0.0
    interpolated: bool = False

    def __deepcopy__(self, memo) -> "ModeState":
        return self  # immutable: a Drake context's copy can share it

    @property
    def stood_up(self) -> bool:
        """Whether the robot is up: locomotion, or a finished stand-up."""
        return self.mode == OperatorMode.LOCOMOTION or (self.mode == OperatorMode.STAND_UP and self.interpolated)


class OperatorModes:
    """See the module docstring. A function of the robot and the settings:
    each call takes the ModeState of the tick before and returns the new one
    (which the caller keeps). `request(state, mode, now)` when the operator
    asks, `commands(state, now, torques, measured)` once per control tick."""

    def __init__(self, description: RobotDescription, config: OperatorModeConfig):
        self.config = config
        height = description.nominal_body_height if config.body_height is None else config.body_height
        self.standing = description.standing_joint_positions(height)
        self.lying, _ = lying_posture(description, config.fold_margin)
        self._kp = np.tile(np.asarray(config.kp, dtype=float), NUM_JOINTS // 3)
        self._kd = np.tile(np.asarray(config.kd, dtype=float), NUM_JOINTS // 3)

    @staticmethod
    def request(state: ModeState, mode: OperatorMode, now: float) -> ModeState:
        """The state after the request: the new mode if the machine can take
        it, else `state` itself (and one log line)."""
        if mode == state.mode:
            return state
        refused = None
        if mode != OperatorMode.DAMPED_STOP and mode not in _ALLOWED[state.mode]:
            refused = f"in mode {state.mode.value}"
        elif mode == OperatorMode.LOCOMOTION and not state.stood_up:
            refused = "before the stand-up has finished"
        if refused is not None:
            LOGGER.warning("operator mode %s refused %s", mode.value, refused)
            return state
        return _enter(state, mode, now)

    def commands(
        self, state: ModeState, now: float, torques: np.ndarray, measured: JointMeasurements
    ) -> tuple[JointCommands, ModeState]:
        """What the joints should do this tick (the supervisor limits it),
        and the state after it."""
        mode = state.mode
        if mode == OperatorMode.LOCOMOTION:  # every tick of a run: nothing else computed
            return JointCommands.torque_only(torques, measured.known_positions()), state
        zeros = np.zeros(NUM_JOINTS)
        position = measured.known_positions()
        if mode in (OperatorMode.STAND_UP, OperatorMode.LIE_DOWN):
            if state.start_positions is None:
                if not np.all(np.isfinite(measured.position)):
                    return JointCommands(position, zeros, zeros, zeros, zeros), state
                state = dataclasses.replace(state, start_positions=tuple(measured.position.tolist()), since=now)
            start = np.array(state.start_positions)
            target = self.standing if mode == OperatorMode.STAND_UP else self.lying
            s = smooth_step((now - state.since) / self.config.stand_up_duration)
            state = dataclasses.replace(state, interpolated=s >= 1.0)
            setpoint = start + s * (target - start)
            if mode == OperatorMode.LIE_DOWN and state.interpolated:
                state = _enter(state, OperatorMode.PASSIVE, now)  # down: the legs go limp from the next tick
            return JointCommands(setpoint, zeros, self._kp.copy(), self._kd.copy(), zeros), state
        # PASSIVE, and DAMPED_STOP until the supervisor takes over
        return JointCommands(position, zeros, zeros, zeros, zeros), state


def _enter(state: ModeState, mode: OperatorMode, now: float) -> ModeState:
    LOGGER.info("operator mode: %s -> %s", state.mode.value, mode.value)
    return ModeState(mode, None, now, False)


__all__ = [
    "ModeState",
    "OperatorMode",
    "OperatorModes",
    "OperatorModeConfig",
    "lying_posture",
    "smooth_step",
]
