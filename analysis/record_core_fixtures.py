"""Golden data for the per-tick laws, recorded from closed-loop runs: every
1 ms tick's inputs and outputs of the leg controller (swing and stance
torques, swing targets), the contact detector, the state estimator (on the
seeded noisy IMU and encoders) and the footstep planner, over 2 s of trot
and of bound; and the robot's states over a 2 s trot on ground truth.

The tests hold the compiled core to these (1e-9 where the arithmetic is the
same): a port of a law that computes something else, or a planted bug in
one (gains swapped, a clamp removed, a noise mis-scaled), shows here even
where the law's own unit tests and a round trip through the emulator agree
with themselves. The first recording was made from the numpy laws, before
the port (commit message of tests/data/core_fixtures.npz).

  .venv/bin/python analysis/record_core_fixtures.py   # rewrites tests/data/core_fixtures.npz

Re-record only when a law changes on purpose, and say why in the commit.
"""

import pathlib

import numpy as np

from diagrams import SCENARIOS_DIR
from diagrams.scenario import load_scenario
from diagrams.simulation import build_simulation, run_simulation

FIXTURE = pathlib.Path(__file__).resolve().parents[1] / "tests" / "data" / "core_fixtures.npz"
# scenario -> (start, stop) of the recorded window (s): the trot from rest to
# 1 m/s, the bound from its first cycles into its run-up to 2.5 m/s
WINDOWS = {"trot": (0.5, 2.5), "bound": (1.0, 3.0)}
GROUND_TRUTH_TROT_SECONDS = 2.0


class _TickRecorder:
    """What one system's discrete update read and wrote at every tick inside
    the window: its input ports, and its discrete state groups (their values
    when the window opens, and after every update)."""

    def __init__(self, system, window, inputs: list[str], state_groups: list[int]):
        self.window = window
        self.rows: dict[str, list] = {name: [] for name in [*inputs, "time"]}
        self.rows.update({f"state{i}": [] for i in state_groups})
        self.initial: dict[str, np.ndarray] | None = None
        self._ports = {name: system.GetInputPort(name) for name in inputs}
        self._groups = state_groups

    def before(self, context) -> bool:
        t = context.get_time()
        inside = self.window[0] - 1e-9 <= t < self.window[1] - 1e-9
        if inside:
            if self.initial is None:
                self.initial = {f"state{i}": context.get_discrete_state(i).get_value().copy() for i in self._groups}
            self.rows["time"].append(t)
            for name, port in self._ports.items():
                self.rows[name].append(np.array(port.Eval(context), dtype=float))
        return inside

    def after(self, discrete_state) -> None:
        for i in self._groups:
            self.rows[f"state{i}"].append(discrete_state.get_vector(i).get_value().copy())

    def arrays(self, prefix: str) -> dict[str, np.ndarray]:
        out = {f"{prefix}/{name}": np.array(rows) for name, rows in self.rows.items()}
        out.update({f"{prefix}/initial_{name}": value for name, value in self.initial.items()})
        return out


def record_window(name: str, window: tuple[float, float]) -> dict[str, np.ndarray]:
    """Runs the scenario to the end of `window`, recording the laws' ticks in it."""
    from cheetah3.systems.contact_detector import ContactDetector
    from cheetah3.systems.footstep_planner import FootstepPlanner
    from cheetah3.systems.leg_controller import LegController
    from cheetah3.systems.state_estimator import StateEstimator

    # The systems declare their events with their bound `_update`: for the
    # run, the class's `_update` is a trampoline to a per-instance recorder.
    updates = {cls: cls._update for cls in (LegController, ContactDetector, StateEstimator)}
    for cls in updates:
        cls._update = lambda self, context, discrete_state: self._recorded_update(context, discrete_state)
    footholds_rows: dict[str, list] = {
        key: [] for key in ("time", "robot_state", "command", "leg_schedule", "ground_plane", "footholds")
    }
    calc_footholds = FootstepPlanner._calc_footholds

    def recorded_calc_footholds(self, context, output):
        calc_footholds(self, context, output)
        t = context.get_time()
        first_of_tick = not footholds_rows["time"] or footholds_rows["time"][-1] != t
        if window[0] - 1e-9 <= t < window[1] - 1e-9 and first_of_tick:
            footholds_rows["time"].append(t)
            for port in ("robot_state", "command", "leg_schedule", "ground_plane"):
                footholds_rows[port].append(np.array(self.GetInputPort(port).Eval(context)))
            footholds_rows["footholds"].append(np.array(output.get_value()))

    FootstepPlanner._calc_footholds = recorded_calc_footholds
    recorders = {}
    try:
        scenario = load_scenario(SCENARIOS_DIR / f"{name}.yaml")
        scenario.duration = window[1]
        simulation = build_simulation(scenario)
        controller = simulation.controller.diagram
        specs = {
            "leg_controller": (
                controller.GetSubsystemByName("leg_controller"),
                ["robot_state", "leg_schedule", "foot_forces", "footholds", "contact"],
                [0, 1, 2],
            ),
            "contact_detector": (
                controller.GetSubsystemByName("contact_detector"),
                ["robot_state", "leg_schedule", "contact_schedule", "joint_torques"],
                [0],
            ),
            "state_estimator": (
                simulation.diagram.GetSubsystemByName("state_estimator"),
                ["imu", "joint_encoders", "leg_schedule"],
                [0],
            ),
        }
        for prefix, (system, inputs, groups) in specs.items():
            recorder = recorders[prefix] = _TickRecorder(system, window, inputs, groups)
            update = updates[type(system)]

            def recorded_update(context, discrete_state, _recorder=recorder, _update=update, _system=system):
                inside = _recorder.before(context)
                _update(_system, context, discrete_state)
                if inside:
                    _recorder.after(discrete_state)

            system._recorded_update = recorded_update
        run_simulation(simulation, stop_on_fall=False)
    finally:
        for cls, update in updates.items():
            cls._update = update
        FootstepPlanner._calc_footholds = calc_footholds
    raw = {}
    for prefix, recorder in recorders.items():
        raw.update(recorder.arrays(prefix))
    raw.update({f"footstep_planner/{key}": np.array(rows) for key, rows in footholds_rows.items()})
    return _shared_streams(name, raw)


def _shared_streams(name: str, raw: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The fixture's layout: the streams that several laws read at a tick
    (the robot state, the clock's leg schedule) once, then what each law
    alone reads and writes; the estimator's covariance by its diagonal after
    the first tick (its full state when the window opens), and what repeats
    a stream (the estimate after tick i is the robot state of tick i + 1;
    the detector's copy of the joint speeds) left out."""
    time = raw["leg_controller/time"]
    robot_state = raw["leg_controller/robot_state"]
    schedule = raw["leg_controller/leg_schedule"]
    for prefix in ("contact_detector", "footstep_planner"):
        assert np.array_equal(raw[f"{prefix}/time"], time), prefix
        assert np.array_equal(raw[f"{prefix}/robot_state"], robot_state), prefix
        assert np.array_equal(raw[f"{prefix}/leg_schedule"], schedule), prefix
    assert np.array_equal(raw["state_estimator/time"], time)
    detected = raw["state_estimator/leg_schedule"]
    assert np.array_equal(np.delete(detected, np.s_[0:4], axis=1), np.delete(schedule, np.s_[0:4], axis=1))
    estimator = raw["state_estimator/state0"]
    # the estimate after tick i is what the controller reads at tick i + 1
    assert np.array_equal(estimator[:-1, :37], robot_state[1:])
    detector = raw["contact_detector/state0"]
    velocity = slice(27, 39)  # the detector keeps the joint speeds it last read
    assert np.array_equal(detector[:, velocity], robot_state[:, 25:37])
    filter_size = 18
    covariance = estimator[:, 37 + filter_size : 37 + filter_size + filter_size**2].reshape(
        -1, filter_size, filter_size
    )
    out = {
        "time": time,
        "robot_state": robot_state,
        "leg_schedule": schedule,
        "leg_controller/foot_forces": raw["leg_controller/foot_forces"],
        "leg_controller/footholds": raw["leg_controller/footholds"],
        "leg_controller/contact": raw["leg_controller/contact"],
        "leg_controller/initial_torques": raw["leg_controller/initial_state0"],
        "leg_controller/initial_memory": raw["leg_controller/initial_state1"],
        "leg_controller/initial_swing_targets": raw["leg_controller/initial_state2"],
        "leg_controller/torques": raw["leg_controller/state0"],
        "leg_controller/memory": raw["leg_controller/state1"],
        "leg_controller/swing_targets": raw["leg_controller/state2"],
        "contact_detector/joint_torques": raw["contact_detector/joint_torques"],
        "contact_detector/initial_state": raw["contact_detector/initial_state0"],
        "contact_detector/state": np.delete(detector, velocity, axis=1),
        "state_estimator/imu": raw["state_estimator/imu"],
        "state_estimator/joint_encoders": raw["state_estimator/joint_encoders"],
        "state_estimator/detected_contact": detected[:, 0:4],
        "state_estimator/initial_state": raw["state_estimator/initial_state0"],
        "state_estimator/last_robot_state": estimator[-1, :37],
        "state_estimator/filter_state": estimator[:, 37 : 37 + filter_size],
        "state_estimator/covariance_diagonal": np.diagonal(covariance, axis1=1, axis2=2).copy(),
        "state_estimator/counters": estimator[:, -2:],
        "footstep_planner/command": raw["footstep_planner/command"],
        "footstep_planner/ground_plane": raw["footstep_planner/ground_plane"],
        "footstep_planner/footholds": raw["footstep_planner/footholds"],
    }
    return {f"{name}/{key}": value for key, value in out.items()}


def record_ground_truth_trot() -> dict[str, np.ndarray]:
    scenario = load_scenario(SCENARIOS_DIR / "trot.yaml")
    scenario.duration = GROUND_TRUTH_TROT_SECONDS
    scenario.state_source = "ground_truth"
    run = run_simulation(build_simulation(scenario), stop_on_fall=False)
    return {"ground_truth_trot/times": run.times, "ground_truth_trot/robot_states": run.robot_states}


def record_cases(count: int = 200, seed: int = 20181001) -> dict[str, np.ndarray]:
    """Seeded random inputs that reach where the closed-loop windows do not:
    footsteps far enough off the hips for the offset clamp, joint states
    across the legs' range for the kinematics and dynamics, and commanded
    torques past the motors' torque-speed curve."""
    from cheetah3 import CHEETAH3_URDF
    from cheetah3.controller_config import SwingConfig
    from cheetah3.legs.footstep_planner import footstep_targets
    from cheetah3.robot.actuator_model import ActuatorConfig, delivered_torques, torque_limits
    from cheetah3.robot.leg_kinematics import LegKinematics
    from cheetah3.robot.robot_description import RobotDescription

    rng = np.random.default_rng(seed)
    description = RobotDescription.from_urdf(CHEETAH3_URDF)
    swing = SwingConfig()
    out: dict[str, list] = {}

    def add(key, value):
        out.setdefault(key, []).append(np.asarray(value, dtype=float))

    for _ in range(count):
        position = rng.uniform(-2, 2, 3)
        yaw = rng.uniform(-np.pi, np.pi)
        velocity = rng.uniform(-8, 8, 3)
        command = rng.uniform(-6, 6, 2)
        yaw_rate = rng.uniform(-3.5, 3.5)
        touchdown = rng.uniform(0, 0.4, 4)
        stance = rng.uniform(0.05, 0.3, 4)
        hips = description.hip_positions + np.c_[rng.uniform(-0.05, 0.05, (4, 2)), np.zeros(4)]
        ground = rng.uniform(-0.3, 0.3)
        targets = footstep_targets(
            position,
            yaw,
            velocity,
            command,
            yaw_rate,
            hips,
            touchdown,
            stance,
            swing.velocity_feedback_gain,
            swing.max_footstep_offset,
            ground,
        )
        add("cases/footstep/inputs", np.concatenate([position, [yaw], velocity, command, [yaw_rate, ground]]))
        add("cases/footstep/hips", hips)
        add("cases/footstep/timing", np.concatenate([touchdown, stance]))
        add("cases/footstep/targets", targets)

    kinematics = LegKinematics(description)
    standing = description.standing_joint_positions(0.45)
    for _ in range(count):
        q = standing + rng.uniform(-0.6, 0.6, 12)
        qd = rng.uniform(-20, 20, 12)
        tilt = rng.normal(0, 0.3, 3)
        gravity = -9.81 * tilt / np.linalg.norm(tilt) if rng.uniform() < 0.5 else np.array([0.0, 0.0, -9.81])
        legs = kinematics.evaluate(q, qd, gravity)
        add("cases/kinematics/q", q)
        add("cases/kinematics/qd", qd)
        add("cases/kinematics/gravity", gravity)
        for field in (
            "foot_positions",
            "foot_velocities",
            "jacobians",
            "operational_space_inertias",
            "bias_accelerations",
            "coriolis_gravity",
            "foot_angular_velocities",
        ):
            add(f"cases/kinematics/{field}", getattr(legs, field))

    for voltage in (65.0, 130.0):
        actuators = ActuatorConfig(voltage=voltage)
        for _ in range(count // 2):
            commanded = rng.uniform(-300, 300, 12)
            speeds = rng.uniform(-35, 35, 12)
            lower, upper = torque_limits(actuators, speeds, description.effort_limits)
            add("cases/actuator/voltage", [voltage])
            add("cases/actuator/commanded", commanded)
            add("cases/actuator/speeds", speeds)
            add("cases/actuator/delivered", delivered_torques(actuators, commanded, speeds))
            add("cases/actuator/lower", lower)
            add("cases/actuator/upper", upper)
    return {key: np.array(rows) for key, rows in out.items()}


def main() -> None:
    arrays = {}
    for name, window in WINDOWS.items():
        arrays.update(record_window(name, window))
    arrays.update(record_ground_truth_trot())
    arrays.update(record_cases())
    FIXTURE.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(FIXTURE, **arrays)
    size = FIXTURE.stat().st_size
    print(f"wrote {FIXTURE} ({size / 1e6:.2f} MB, {len(arrays)} arrays)")
    for key, value in sorted(arrays.items()):
        print(f"  {key}: {value.shape}")


if __name__ == "__main__":
    main()
