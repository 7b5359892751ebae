"""How much of a gait's pitch (and roll) the MPC plans: at every MPC step of
the last `--cycles` gait cycles of a run at a gait's top speed, the motion
the MPC's model predicts under the plan it makes (ConvexMpc.planned_motion)
beside the motion the robot makes. The reference plans no pitch on flat
ground; what the plan holds is the pitch the MPC accepts to carry the body
on its feet (a bound's alternating support cannot hold it level), the rest
is what the model leaves out.

  .venv/bin/python analysis/planned_pitch.py [--gait bound] [--speed 2.5] [--state-source estimator]
      [--cycles 4] [--seconds 6]
"""

from __future__ import annotations

import argparse

import numpy as np

from cheetah3.mpc import single_rigid_body as srb


def planned_and_actual(
    gait: str, speed: float, state_source: str = "estimator", seconds: float = 6.0, cycles: int = 4, seed: int = 1
) -> dict:
    """Over the last `cycles` cycles of `seconds` of `gait` at `speed`: the
    largest |pitch| and |roll| (deg) the robot makes, the largest its MPC
    plans (over each plan's first cycle of steps, every MPC step), and
    their means."""
    from cheetah3.diagrams.api import CommandSegment, Scenario
    from cheetah3.diagrams.runner import build_diagram, start_simulator
    from cheetah3.diagrams.scenario import Sensors
    from cheetah3.robot.robot_state import RobotState

    commands = [CommandSegment(0.0, "stand"), CommandSegment(0.5, gait), CommandSegment(1.5, gait, vx=speed)]
    scenario = Scenario.for_robot(
        duration=seconds, state_source=state_source, sensors=Sensors(seed=seed), commands=commands
    )
    table = scenario.gait_library()[gait]
    run = build_diagram(scenario)
    simulator = start_simulator(run)
    mpc = run.controller.mpc
    step = table.mpc_step
    start = seconds - cycles * table.period
    planned, actual = [], []
    t = np.ceil(start / step) * step
    while t < seconds - 1e-9:
        simulator.AdvanceTo(t - 0.5 * scenario.plant_time_step)  # the instant's state, before its update
        context = simulator.get_context()
        motion = mpc.planned_motion(context)[: table.segments]
        planned.append(np.degrees(np.abs(motion[:, [srb.ORIENTATION.start, srb.ORIENTATION.start + 1]]).max(axis=0)))
        state = RobotState.from_vector(run.state_logger.Eval(context))
        actual.append(np.degrees(np.abs(state.rpy[:2])))
        t += step
    planned, actual = np.array(planned), np.array(actual)
    return {
        "gait": gait,
        "speed": speed,
        "actual_pitch_max": float(actual[:, 1].max()),
        "planned_pitch_max": float(planned[:, 1].max()),
        "planned_pitch_mean": float(planned[:, 1].mean()),
        "actual_roll_max": float(actual[:, 0].max()),
        "planned_roll_max": float(planned[:, 0].max()),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--gait", default="bound")
    parser.add_argument("--speed", type=float, default=2.5)
    parser.add_argument("--state-source", default="estimator", choices=("estimator", "ground_truth"))
    parser.add_argument("--cycles", type=int, default=4)
    parser.add_argument("--seconds", type=float, default=6.0, help="simulated; the last --cycles cycles are measured")
    args = parser.parse_args(argv)
    row = planned_and_actual(args.gait, args.speed, args.state_source, seconds=args.seconds, cycles=args.cycles)
    print(
        f"{row['gait']} at {row['speed']:g} m/s ({args.state_source}): pitch up to {row['actual_pitch_max']:.1f} deg; "
        f"the MPC's plans pitch up to {row['planned_pitch_max']:.1f} deg (over each plan's cycle, "
        f"{row['planned_pitch_mean']:.1f} on average), so {row['actual_pitch_max'] - row['planned_pitch_max']:.1f} "
        f"deg is not planned; roll {row['actual_roll_max']:.1f}, planned {row['planned_roll_max']:.1f} deg"
    )


if __name__ == "__main__":
    main()
