"""Golden data for the safety supervisor's command limits
(tests/data/safety_fixtures.npz), and the command that re-records it.

The fixture holds 400 seeded cases on the Cheetah 3's limits, 12 joints
each: setpoints and gains across and past their limits, joints measured
inside, near and past the soft stops (the velocity clamp, the torque cap
that counts the motor's own PD, the soft stop's push-back), and the
commands the limiter made of them. The inputs were recorded with the numpy
limiter the core replaced (`git show f4d6b97:analysis/record_safety_fixtures.py`);
they stay as they are. tests/test_hardware.py holds the core's limiter
(SafetySupervisor._limit and a running tick) to the recorded commands.

When the limits change on purpose, re-record (`make fixtures` runs this
script too): the limited commands are recomputed by the current core on the
recorded inputs and each array that moved is printed with its largest
change, for the commit message.

  .venv/bin/python analysis/record_safety_fixtures.py [--check]
"""

from __future__ import annotations

import pathlib
import sys

import numpy as np

from analysis.record_core_fixtures import re_record
from cheetah3.hardware.safety_supervisor import JointCommands, JointMeasurements, SafetyLimits, SafetySupervisor
from cheetah3.robot.robot_description import NUM_JOINTS, RobotDescription

FIXTURE = pathlib.Path(__file__).resolve().parents[1] / "tests" / "data" / "safety_fixtures.npz"
FIELDS = ("position", "velocity", "kp", "kd", "torque")


def limited_commands(fixture) -> dict[str, np.ndarray]:
    """limited/<field> (cases, 12): the current limiter's commands for the
    fixture's desired commands and measured joints."""
    supervisor = SafetySupervisor(SafetyLimits.from_model(RobotDescription.from_robot("cheetah3")))
    cases = len(fixture["measured/position"])
    outputs = {f"limited/{f}": np.empty((cases, NUM_JOINTS)) for f in FIELDS}
    for case in range(cases):
        desired = JointCommands(*(fixture[f"desired/{f}"][case] for f in FIELDS))
        q, qd = fixture["measured/position"][case], fixture["measured/velocity"][case]
        limited = supervisor._limit(desired, JointMeasurements(q, qd, np.zeros(NUM_JOINTS), np.zeros(NUM_JOINTS)))
        for f in FIELDS:
            outputs[f"limited/{f}"][case] = getattr(limited, f)
    return outputs


def main(argv: list[str] | None = None) -> int:
    return re_record(FIXTURE, limited_commands, __doc__.splitlines()[0], argv)


if __name__ == "__main__":
    sys.exit(main())
