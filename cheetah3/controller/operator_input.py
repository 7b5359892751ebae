"""OperatorInput: what the controller asks of an operator, whoever it is: the
scripted schedule (OperatorCommandSource) or a gamepad (GamepadCommandSource).

A Drake system with the output ports
  command (OperatorCommandVector): vx, vy (m/s, body heading frame),
    yaw_rate (rad/s), body_height (m);
  gait_index (abstract int): index in `gaits` of the gait asked for;
  mode_request (abstract OperatorMode): the operator mode asked for (a
    robot's; a simulation ignores it);
and `gaits`, the gait tables gait_index counts in (the GaitClock is built
for them).
"""

from __future__ import annotations

from typing import Protocol

from cheetah3.gait.gait_table import GaitTable


class OperatorInput(Protocol):
    gaits: list[GaitTable]

    def GetOutputPort(self, name: str): ...  # noqa: N802 (Drake's name)


__all__ = ["OperatorInput"]
