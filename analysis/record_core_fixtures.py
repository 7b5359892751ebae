"""Golden data for the per-tick laws and the closed loop
(tests/data/core_fixtures.npz), and the replays that hold the compiled core
to it (tests/test_core_fixtures.py).

The fixture holds, for every 1 ms tick of 2 s of trot and of bound, each
stateful law's inputs and outputs: the leg controller (torques, swing
targets, memory), the contact detector's state, the state estimator (its
estimate, filter state, covariance and counters on the seeded noisy sensors)
and the footstep planner's footholds; seeded cases past the footstep clamp,
across the legs' range and past the torque-speed curve; and the robot's states
over a 2 s trot on ground truth, the whole loop. The per-tick inputs were
recorded from closed-loop runs of the numpy laws the core replaced
(`git show f01379e:analysis/record_core_fixtures.py`); they stay as they are.

Each law is replayed here on those inputs, from its state when the window
opened, so an error anywhere in it shows at the tick it first matters. The
test holds each replay to the recorded outputs (1e-9; the closed loop 1e-6).

The fixture's history (say why in the commit when it moves): the
estimator's recorded start (`initial_state`) was split into its filter
memory and `initial_estimate` when the estimate stopped being kept twice (no
value changed); the leg controller's torques and the ground-truth trot last moved when the
swing law's reference, seen from the turning body, took the Coriolis and centripetal
accelerations of its axes (issue 35's 6 m/s gallop: the trot's torques by up to 4.0 N m and
the bound's by 17; the trot's states by up to 1.8 rad/s, a swing joint's velocity, the body's
position 2.7e-4 m, roll and pitch 0.09 deg); before, when the reference's yaw began to start
from the measured yaw and turn back to the held heading at its error low-passed over a gait
cycle (up to 2.9e-3, a joint velocity in rad/s, the roll rate
2.5e-3 rad/s, the body's position 7e-5 m); before, when the reference's velocity began turning
with the measured yaw instead of the held heading (the 6 m/s gallop's crab;
up to 4.6e-3) together with the MPC taking the condensed QP's
exact unconstrained minimiser where no constraint binds instead of OSQP's
answer to 1e-5 (its states by up to 5e-5, a joint velocity; the body's
position by 2e-7 m); before, when the MPC's weights moved to the heading
frame and its reference began holding the heading across plans (up to
5e-3), when the roll-rate weight went from 0.02 to 0.05, and when the
footholds moved to the MPC's rate and the contact detection into the leg
controller's tick.

When a law changes on purpose, re-record (`make fixtures`, which runs this
script): every output is recomputed by the current core on the recorded
inputs, the ground-truth trot is run again, and each array that moved is
printed with its largest change, for the commit message.

  .venv/bin/python analysis/record_core_fixtures.py [--check]
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

from cheetah3 import _core
from cheetah3.controller.footstep_planner import FootstepPlanner
from cheetah3.controller.leg_controller import initial_leg_state, leg_control_config
from cheetah3.controller_config import ControllerConfig
from cheetah3.core_structs import core_struct
from cheetah3.diagrams import SCENARIOS_DIR
from cheetah3.diagrams.scenario import load_scenario
from cheetah3.gait.gait_table import gait_by_name
from cheetah3.legs.footstep_planner import footstep_targets
from cheetah3.robot.actuator_model import ActuatorConfig, delivered_torques, torque_limits
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import GRAVITY, RobotDescription
from cheetah3.signals import EstimatorStateVector, GaitTimingVector, LegStateVector

FIXTURE = pathlib.Path(__file__).resolve().parents[1] / "tests" / "data" / "core_fixtures.npz"
SCENARIOS = ("trot", "bound")
GROUND_TRUTH_TROT_SECONDS = 2.0
FILTER_SIZE = 18  # the position-velocity filter's state (body position and velocity, four feet)
KINEMATICS_FIELDS = (
    "foot_positions",
    "foot_velocities",
    "jacobians",
    "operational_space_inertias",
    "bias_accelerations",
    "coriolis_gravity",
    "foot_angular_velocities",
)

# The recorded `leg_schedule` (30 per tick): the layout of the gait clock's
# output of that name when the fixture was recorded (the clock now publishes
# the gait's timing alone, GaitTimingVector, from which each tick's schedule
# follows).
RECORDED_SCHEDULE = {
    "contact": slice(0, 4),
    "phase": slice(4, 8),
    "stance_duration": slice(8, 12),
    "swing_duration": slice(12, 16),
    "time_to_touchdown": slice(16, 20),
    "swing_height": 20,
    "foothold_offsets": slice(21, 29),
    "horizontal_fraction": 29,
}

Arrays = dict[str, np.ndarray]


def recorded_schedule(fixture, scenario: str, field: str) -> np.ndarray:
    return fixture[f"{scenario}/leg_schedule"][:, RECORDED_SCHEDULE[field]]


def recorded_gait_timing(fixture, scenario: str) -> tuple[np.ndarray, np.ndarray]:
    """The GaitTimingVector of the gait that ran through the recorded window:
    the scenario's gait, from the cycle start (on the 1 ms grid) whose
    schedule is the recorded one at every tick but its event ticks; and
    those ticks (a mask): where the recording's rounding counted an event's
    own instant (a touchdown, a lift-off) as the last tick of the phase
    before it, the core counts it as the new phase's first, the same every
    cycle (core/src/gait_schedule.cpp)."""
    gait = gait_by_name(scenario)
    period, offsets, duty_factors = gait.timing()
    times = fixture[f"{scenario}/time"]
    phase = recorded_schedule(fixture, scenario, "phase")
    recorded = np.hstack(
        [recorded_schedule(fixture, scenario, name) for name in ("contact", "phase", "time_to_touchdown")]
    )
    at_event = np.any(np.isclose(phase, 0.0) | np.isclose(phase, 1.0), 1)

    def differing(start: float) -> np.ndarray:
        schedule = [np.concatenate(_core.gait_leg_state(period, offsets, duty_factors, t - start)) for t in times]
        return ~np.all(np.isclose(schedule, recorded, rtol=0, atol=1e-12), axis=1)

    starts = [
        (start, differing(start))
        for start in np.round(np.arange(0.0, times[0] + 1e-9, 0.001), 6)
        if not differing(start)[~at_event].any()
    ]
    start, events = starts[0]  # the earliest (one a whole cycle later schedules alike)
    timing = GaitTimingVector.of(period=period, offsets=offsets, duty_factors=duty_factors, cycle_start=start)
    timing.set_foothold_offsets(fixture[f"{scenario}/leg_schedule"][0, RECORDED_SCHEDULE["foothold_offsets"]])
    return timing.value(), events


LEG_SCHEDULE_FIELDS = ("contact", "phase", "stance_duration", "swing_duration", "swing_height", "horizontal_fraction")


def replay_leg_controller(fixture, scenario: str, description: RobotDescription) -> Arrays:
    """The leg law on the recorded robot states, schedule, foot forces,
    footholds and contact: its torques, memory (lift-off points, last
    contact) and swing targets per tick."""
    data = lambda key: fixture[f"{scenario}/{key}"]  # noqa: E731
    config = leg_control_config(description, load_scenario(SCENARIOS_DIR / f"{scenario}.yaml").controller)
    law = _core.LegControlLaw(LegKinematics(description).core, config)
    memory = _core.LegControlMemory()
    memory.liftoff = data("leg_controller/initial_memory")[:12].reshape(4, 3)
    memory.last_contact = data("leg_controller/initial_memory")[12:]
    memory.swing_targets = data("leg_controller/initial_swing_targets").reshape(4, 3)
    recorded = {name: recorded_schedule(fixture, scenario, name) for name in LEG_SCHEDULE_FIELDS}
    schedule = _core.LegSchedule()
    torques, memories, swing_targets = [], [], []
    for tick, robot_state in enumerate(data("robot_state")):
        for name, values in recorded.items():
            setattr(schedule, name, values[tick])
        torques.append(
            law.update(
                robot_state,
                schedule,
                data("leg_controller/foot_forces")[tick].reshape(4, 3),
                data("leg_controller/footholds")[tick].reshape(4, 3),
                data("leg_controller/contact")[tick],
                memory,
            )
        )
        memories.append(np.concatenate([memory.liftoff.flatten(), memory.last_contact]))
        swing_targets.append(memory.swing_targets.flatten())
    return {
        f"{scenario}/leg_controller/torques": np.array(torques),
        f"{scenario}/leg_controller/memory": np.array(memories),
        f"{scenario}/leg_controller/swing_targets": np.array(swing_targets),
    }


CONTACT_DETECTOR_SPEEDS = slice(27, 39)  # the detector's copy of the joint speeds, not in the fixture


def replay_contact_detector(fixture, scenario: str, description: RobotDescription) -> Arrays:
    """The contact detector on the recorded states, schedule and torques: its
    state per tick (without its copy of the joint speeds)."""
    config = ControllerConfig()
    detector = _core.ContactDetector(
        LegKinematics(description).core,
        core_struct(config.contact_detection),
        description.foot_radius,
        config.leg_control_period,
        GRAVITY,
    )
    state = _core.unpack_detector_state(fixture[f"{scenario}/contact_detector/initial_state"])
    states = []
    for tick, robot_state in enumerate(fixture[f"{scenario}/robot_state"]):
        detector.update(
            robot_state,
            recorded_schedule(fixture, scenario, "contact")[tick],
            recorded_schedule(fixture, scenario, "phase")[tick],
            recorded_schedule(fixture, scenario, "stance_duration")[tick],
            fixture[f"{scenario}/contact_detector/joint_torques"][tick],
            state,
        )
        states.append(_core.pack_detector_state(state))
    return {f"{scenario}/contact_detector/state": np.delete(np.array(states), CONTACT_DETECTOR_SPEEDS, axis=1)}


def replay_state_estimator(fixture, scenario: str, description: RobotDescription) -> Arrays:
    """The state estimator on the recorded IMU samples, encoders and detected
    contact, per tick: the robot state it publishes (the recorded robot
    states are its estimates: tick k's input to the other laws is tick k-1's
    estimate, the last one `last_robot_state`), its filter state, covariance
    diagonal and counters. It starts from the recorded filter memory
    (`initial_state`, an EstimatorStateVector) and estimate
    (`initial_estimate`)."""
    config = ControllerConfig()
    estimator = _core.StateEstimator(
        LegKinematics(description).core,
        description.foot_radius,
        config.leg_control_period,
        core_struct(config.estimator),
        GRAVITY,
    )
    state = fixture[f"{scenario}/state_estimator/initial_state"].copy()
    estimate = fixture[f"{scenario}/state_estimator/initial_estimate"].copy()
    phase = recorded_schedule(fixture, scenario, "phase")
    contact = fixture[f"{scenario}/state_estimator/detected_contact"]
    legs = LegStateVector(initial_leg_state())
    states, estimates = [], []
    for tick, imu in enumerate(fixture[f"{scenario}/state_estimator/imu"]):
        legs.set_contact(contact[tick])
        legs.set_phase(phase[tick])
        estimator.update(
            state, estimate, imu, fixture[f"{scenario}/state_estimator/joint_encoders"][tick], legs.value()
        )
        states.append(state.copy())
        estimates.append(estimate.copy())
    fields = EstimatorStateVector.slices()
    states, estimates = np.array(states), np.array(estimates)
    covariance = states[:, fields["covariance"]].reshape(-1, FILTER_SIZE, FILTER_SIZE)
    return {
        f"{scenario}/robot_state": np.vstack([fixture[f"{scenario}/robot_state"][:1], estimates[:-1]]),
        f"{scenario}/state_estimator/last_robot_state": estimates[-1],
        f"{scenario}/state_estimator/filter_state": states[:, fields["filter"]],
        f"{scenario}/state_estimator/covariance_diagonal": np.diagonal(covariance, axis1=1, axis2=2),
        f"{scenario}/state_estimator/counters": np.column_stack(
            [states[:, fields["initialized"]], states[:, fields["rejected"]]]
        ),
    }


def replay_footstep_planner(fixture, scenario: str, description: RobotDescription) -> Arrays:
    """The FootstepPlanner system on the recorded states, commands and ground
    planes, under the recorded gait's timing: its footholds per tick."""
    config = load_scenario(SCENARIOS_DIR / f"{scenario}.yaml").controller
    system = FootstepPlanner(description, config.swing)
    context = system.CreateDefaultContext()
    port = system.GetOutputPort("footholds")
    legs = LegStateVector(initial_leg_state())
    inputs = {
        "robot_state": fixture[f"{scenario}/robot_state"],
        "command": fixture[f"{scenario}/footstep_planner/command"],
    }
    timing, _ = recorded_gait_timing(fixture, scenario)
    system.GetInputPort("gait_timing").FixValue(context, timing)
    footholds = []
    for tick, t in enumerate(fixture[f"{scenario}/time"]):
        context.SetTime(t)
        for name, values in inputs.items():
            system.GetInputPort(name).FixValue(context, values[tick])
        legs.set_ground_plane(fixture[f"{scenario}/footstep_planner/ground_plane"][tick])
        system.GetInputPort("leg_state").FixValue(context, legs.value())
        footholds.append(port.Eval(context).copy())
    return {f"{scenario}/footstep_planner/footholds": np.array(footholds)}


def replay_footstep_cases(fixture, max_offset: float | None = None) -> Arrays:
    """eq. 33's footholds on the seeded cases (`max_offset`: the clamp; the
    configuration's by default)."""
    swing = ControllerConfig().swing
    max_offset = swing.max_footstep_offset if max_offset is None else max_offset
    targets = []
    for row, hip, times in zip(
        fixture["cases/footstep/inputs"], fixture["cases/footstep/hips"], fixture["cases/footstep/timing"]
    ):
        position, yaw, velocity, command, yaw_rate, ground = row[0:3], row[3], row[4:7], row[7:9], row[9], row[10]
        targets.append(
            footstep_targets(
                position,
                yaw,
                velocity,
                command,
                yaw_rate,
                hip,
                times[:4],
                times[4:],
                swing.velocity_feedback_gain,
                max_offset,
                ground,
            )
        )
    return {"cases/footstep/targets": np.array(targets)}


def replay_kinematics_cases(fixture, kinematics: LegKinematics) -> Arrays:
    """The legs' kinematics and dynamics on the seeded joint states."""
    q, qd, gravity = fixture["cases/kinematics/q"], fixture["cases/kinematics/qd"], fixture["cases/kinematics/gravity"]
    evaluated = [kinematics.evaluate(q[index], qd[index], gravity[index]) for index in range(len(q))]
    return {
        f"cases/kinematics/{field}": np.array([getattr(legs, field) for legs in evaluated])
        for field in KINEMATICS_FIELDS
    }


def replay_actuator_cases(fixture, description: RobotDescription) -> Arrays:
    """The torque-speed model on the seeded commands and speeds."""
    delivered, lower, upper = [], [], []
    for index, voltage in enumerate(fixture["cases/actuator/voltage"][:, 0]):
        config = ActuatorConfig(voltage=float(voltage))
        commanded, speeds = fixture["cases/actuator/commanded"][index], fixture["cases/actuator/speeds"][index]
        delivered.append(delivered_torques(config, commanded, speeds))
        low, high = torque_limits(config, speeds, description.effort_limits)
        lower.append(low)
        upper.append(high)
    return {
        "cases/actuator/delivered": np.array(delivered),
        "cases/actuator/lower": np.array(lower),
        "cases/actuator/upper": np.array(upper),
    }


def record_ground_truth_trot() -> Arrays:
    """The whole loop: 2 s of trot on ground truth, its states."""
    from cheetah3.diagrams.runner import build_diagram, run_diagram

    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = GROUND_TRUTH_TROT_SECONDS
    scenario.state_source = "ground_truth"
    run = run_diagram(build_diagram(scenario), stop_on_fall=False)
    return {"ground_truth_trot/times": run.times, "ground_truth_trot/robot_states": run.robot_states}


def replay_all(fixture) -> Arrays:
    """Every output of the fixture, recomputed by the current code on its
    inputs. As in the closed loop, the estimator's estimates are the robot
    states the other laws are replayed on."""
    description = RobotDescription.from_robot("cheetah3")
    outputs: Arrays = {}
    for scenario in SCENARIOS:
        estimated = replay_state_estimator(fixture, scenario, description)
        outputs |= estimated
        inputs = fixture | estimated
        for replay in (replay_leg_controller, replay_contact_detector, replay_footstep_planner):
            outputs |= replay(inputs, scenario, description)
    outputs |= replay_footstep_cases(fixture)
    outputs |= replay_kinematics_cases(fixture, LegKinematics(description))
    outputs |= replay_actuator_cases(fixture, description)
    outputs |= record_ground_truth_trot()
    return outputs


def changes(fixture, outputs: Arrays) -> list[str]:
    """One line per output that differs from the fixture by more than
    rounding: its largest change."""
    lines = []
    for key, value in sorted(outputs.items()):
        if key not in fixture:
            lines.append(f"{key}: new, shape {value.shape}")
        elif fixture[key].shape != value.shape:
            lines.append(f"{key}: shape {fixture[key].shape} -> {value.shape}")
        else:
            change = np.abs(np.asarray(fixture[key], float) - np.asarray(value, float))
            moved = change > 1e-12 * max(1.0, np.abs(value).max(initial=0.0))
            if not moved.any():
                continue  # the order of floating-point operations, not a change
            rows = f", {np.mean(moved.reshape(len(moved), -1).any(axis=1)):.1%} of its rows" if value.ndim > 1 else ""
            lines.append(f"{key}: moved by up to {change.max():.3g} ({np.mean(moved):.1%} of its entries{rows})")
    return lines


def re_record(path: pathlib.Path, compute, description: str, argv: list[str] | None = None) -> int:
    """The command line of a golden fixture's re-recording: `compute(fixture)`
    gives the arrays the current code makes of the fixture at `path`; each
    array that moved is printed with its largest change, and with --check
    nothing is written."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--check", action="store_true", help="say what would change, write nothing")
    args = parser.parse_args(argv)
    fixture = dict(np.load(path))
    outputs = compute(fixture)
    moved = changes(fixture, outputs)
    print("\n".join(moved) if moved else "nothing moved: the fixture is what the current code computes")
    if args.check or not moved:
        return 0
    np.savez_compressed(path, **(fixture | outputs))
    print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB): say in the commit why these moved")
    return 0


def main(argv: list[str] | None = None) -> int:
    return re_record(FIXTURE, replay_all, __doc__.splitlines()[0], argv)


if __name__ == "__main__":
    sys.exit(main())
