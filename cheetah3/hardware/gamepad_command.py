"""GamepadCommandSource: the operator on a gamepad, behind the ports of the
scripted OperatorCommandSource (one OperatorInput for both).

Every `period` it polls the pad (cheetah3.hardware.gamepad: a live evdev
device, or recorded events) and updates its state:
  * with the dead-man held, the sticks set the target speeds (vx, vy, yaw
    rate, up to the layout's maxima) and the gait buttons the gait; released,
    the target speeds are zero (the gait stays);
  * START asks to stand up (from passive or lying down), and once up to walk;
    BACK to lie down; the guide button for the damped stop;
  * the command moves towards its target within the CommandRateLimits.
The body height holds `body_height`.

Output ports (state outputs: no Python runs when they are read):
  command (OperatorCommandVector).
  gait_index (abstract int): index in `gaits` of the gait asked for.
  mode_request (abstract OperatorMode).
State: the command (discrete) and the choice (abstract: gait, mode).
The pad itself is outside the context: it is the world's input.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from cheetah3.controller.operator_command import CommandRateLimits
from cheetah3.gait.gait_table import GAITS, GaitTable, gait_by_name
from cheetah3.operator_mode import OperatorMode
from cheetah3.witness_functions import WithoutWitnessFunctions


@dataclasses.dataclass(frozen=True)
class GamepadChoice:
    """The gait (index in the source's gaits) and the mode asked for."""

    gait_index: int
    mode: OperatorMode


class GamepadCommandSource(WithoutWitnessFunctions, LeafSystem):
    def __init__(
        self,
        gamepad,
        body_height: float,
        limits: CommandRateLimits | None = None,
        initial_mode: OperatorMode = OperatorMode.LOCOMOTION,
        period: float = 0.02,
        gaits: dict[str, GaitTable] = GAITS,
    ):
        """gamepad: has `reader.layout` and `poll(now) -> GamepadState`
        (EvdevGamepad, RecordedGamepad)."""
        super().__init__()
        self._gamepad = gamepad
        layout = gamepad.reader.layout
        self._layout = layout
        names = list(dict.fromkeys(["stand", *layout.gait_buttons.values()]))
        self.gaits: list[GaitTable] = [gait_by_name(name, gaits) for name in names]
        self._gait_of_button = {button: names.index(name) for button, name in layout.gait_buttons.items()}
        limits = CommandRateLimits() if limits is None else limits
        self._rates = np.array([limits.acceleration, limits.acceleration, limits.yaw_acceleration, limits.height_rate])
        self._period = period
        self._body_height = body_height
        self._command = self.DeclareDiscreteState(BasicVector([0.0, 0.0, 0.0, body_height]))
        self._choice = self.DeclareAbstractState(AbstractValue.Make(GamepadChoice(0, initial_mode)))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._poll)
        self.DeclareStateOutputPort("command", self._command)
        ticket = {self.abstract_state_ticket(self._choice)}
        self.DeclareAbstractOutputPort(
            "gait_index", lambda: AbstractValue.Make(0), lambda c, o: o.set_value(self._chosen(c).gait_index), ticket
        )
        self.DeclareAbstractOutputPort(
            "mode_request",
            lambda: AbstractValue.Make(initial_mode),
            lambda c, o: o.set_value(self._chosen(c).mode),
            ticket,
        )

    def _chosen(self, context) -> GamepadChoice:
        return context.get_abstract_state(self._choice).get_value()

    def _poll(self, context, state):
        command = context.get_discrete_state(self._command).CopyToVector()
        gait, mode = self._chosen(context).gait_index, self._chosen(context).mode
        pad = self._gamepad.poll(context.get_time())
        layout = self._layout
        deadman = layout.deadman_button in pad.held
        target = np.array([0.0, 0.0, 0.0, self._body_height])
        if deadman:
            target[0] = -pad.axes.get(layout.forward_axis, 0.0) * layout.max_vx
            target[1] = -pad.axes.get(layout.sideways_axis, 0.0) * layout.max_vy
            target[2] = -pad.axes.get(layout.yaw_axis, 0.0) * layout.max_yaw_rate
        for button in pad.take_presses():
            if deadman and button in self._gait_of_button:
                gait = self._gait_of_button[button]
            mode = self._mode_after(mode, button)
        step = self._rates * self._period
        command += np.clip(target - command, -step, step)
        state.get_mutable_discrete_state(self._command).set_value(command)
        state.get_mutable_abstract_state(self._choice).set_value(GamepadChoice(gait, mode))

    def _mode_after(self, mode: OperatorMode, button: int) -> OperatorMode:
        layout = self._layout
        if button == layout.damped_stop_button:
            return OperatorMode.DAMPED_STOP
        if button == layout.lie_down_button and mode in (OperatorMode.STAND_UP, OperatorMode.LOCOMOTION):
            return OperatorMode.LIE_DOWN
        if button == layout.stand_up_button:
            if mode in (OperatorMode.PASSIVE, OperatorMode.LIE_DOWN):
                return OperatorMode.STAND_UP
            if mode == OperatorMode.STAND_UP:
                return OperatorMode.LOCOMOTION
        return mode


__all__ = ["GamepadCommandSource"]
