"""The operator's modes of a robot, as the controller and the operator's
inputs name them: an abstract value on the ports that carry them
(`mode_request`, `operator_mode`). Their state machine on a robot, in front
of the safety supervisor, is cheetah3.hardware.operator_modes."""

import enum


class OperatorMode(enum.Enum):
    """PASSIVE: limp legs. STAND_UP: to the standing posture on the motors'
    PD. LOCOMOTION: the MPC and leg control. LIE_DOWN: back to the lying
    posture. DAMPED_STOP: the supervisor's damped stop (the end)."""

    PASSIVE = "passive"
    STAND_UP = "stand_up"
    LOCOMOTION = "locomotion"
    LIE_DOWN = "lie_down"
    DAMPED_STOP = "damped_stop"


def mode_by_name(name: str) -> OperatorMode:
    """The mode called `name`; ValueError naming the known modes otherwise."""
    try:
        return OperatorMode(name)
    except ValueError:
        known = ", ".join(mode.value for mode in OperatorMode)
        raise ValueError(f"unknown operator mode {name!r}; known modes: {known}") from None


__all__ = ["OperatorMode", "mode_by_name"]
