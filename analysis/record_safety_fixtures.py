"""Golden data for the safety supervisor's command limits
(tests/data/safety_fixtures.npz), recorded from the numpy limiter
(SafetySupervisor._limit) before the compiled core takes it over.

Seeded cases on the Cheetah 3's limits, 12 joints each: setpoints and gains
across and past their limits (negative gains, velocities and torques beyond
the limits), and joints measured inside, near and past the soft stops, so
that every branch of the limiter shows: the velocity clamp, the torque cap
that counts the motor's own PD, and the soft stop's push-back with the
command that pushes back harder left standing.

  .venv/bin/python analysis/record_safety_fixtures.py
"""

import pathlib

import numpy as np

from cheetah3.hardware.safety_supervisor import JointCommands, JointMeasurements, SafetyLimits, SafetySupervisor
from cheetah3.robot.robot_description import NUM_JOINTS, RobotDescription

FIXTURE = pathlib.Path(__file__).resolve().parents[1] / "tests" / "data" / "safety_fixtures.npz"
CASES = 400
FIELDS = ("position", "velocity", "kp", "kd", "torque")


def main() -> None:
    limits = SafetyLimits.from_model(RobotDescription.from_robot("cheetah3"))
    supervisor = SafetySupervisor(limits)
    rng = np.random.default_rng(20261218)
    lower, upper = limits.position_lower, limits.position_upper
    arrays = {name: [] for name in [f"desired/{f}" for f in FIELDS] + ["measured/position", "measured/velocity"]}
    arrays.update({f"limited/{f}": [] for f in FIELDS})
    for case in range(CASES):
        span = upper - lower
        # a third of the cases hold the joints near the soft stops, from inside and outside
        if case % 3 == 0:
            edge = np.where(rng.random(NUM_JOINTS) < 0.5, lower, upper)
            q = edge + rng.uniform(-2, 2, NUM_JOINTS) * limits.soft_stop_margin
        else:
            q = rng.uniform(lower - 0.1 * span, upper + 0.1 * span)
        qd = rng.uniform(-1.2, 1.2, NUM_JOINTS) * limits.velocity
        desired = JointCommands(
            rng.uniform(lower - 0.2, upper + 0.2),
            rng.uniform(-1.5, 1.5, NUM_JOINTS) * limits.velocity,
            rng.uniform(-20.0, 300.0, NUM_JOINTS),
            rng.uniform(-1.0, 12.0, NUM_JOINTS),
            rng.uniform(-1.5, 1.5, NUM_JOINTS) * limits.torque,
        )
        if case % 5 == 0:  # torque-only commands, as the locomotion mode sends
            desired = JointCommands.torque_only(desired.torque, q)
        measured = JointMeasurements(q, qd, np.zeros(NUM_JOINTS), np.zeros(NUM_JOINTS))
        limited = supervisor._limit(desired, measured)
        for f in FIELDS:
            arrays[f"desired/{f}"].append(getattr(desired, f))
            arrays[f"limited/{f}"].append(getattr(limited, f))
        arrays["measured/position"].append(q)
        arrays["measured/velocity"].append(qd)
    np.savez_compressed(FIXTURE, **{name: np.array(values) for name, values in arrays.items()})
    beyond = np.array(arrays["limited/kd"]) == limits.soft_stop_kd
    print(f"wrote {FIXTURE}: {CASES} cases, {int(beyond.sum())} joint commands pushed back at a soft stop")


if __name__ == "__main__":
    main()
