"""run.rrd: a rerun recording of a run, written after it from its record
(diagrams.runner.ScenarioRun), with its blueprint (diagrams.rerun_frames).

The 3D view: the robot from its URDF, posed at every logged sample (the
body's transform and the joints', as columns); the terrain's boxes; at
FRAME_RATE a second of simulated time, the feet, the MPC's forces on them,
the contact forces and the MPC's predicted path of the body over its
horizon, with the net force it plans at each step. The time series, on the `sim_time` timeline (each under the path
of its panel, rerun_frames.PANELS):
  velocity/{command,measured}/{vx,vy,yaw_rate}: m/s in the body's heading
    frame, rad/s (the yaw rate the heading's, d(yaw)/dt);
    velocity/measured/omega_z: the body's angular velocity about the
    world's z axis (rad/s; cheetah3.diagrams.metrics.body_motion).
  attitude/{roll,pitch} (rad), attitude/height/{command,measured} (m of the
    body origin above the terrain).
  feet/<leg>/{ground_force_z,planned_force_z} (N), feet/<leg>/{contact,
    scheduled} (1 or 0).
  joint_torques/<joint> (N m, commanded), joint_angles/<joint> (rad).
  estimate/<quantity>/{estimate,truth}: position x, y, z (m), velocity vx,
    vy, vz (m/s, world), roll, pitch, yaw (rad); where the run had an
    estimator (truth: where there is a ground truth beside it).
  mpc/solve_time_ms.
The MPC's horizon is drawn in the 3D view: world/mpc/predicted_path, and
world/mpc/planned_forces the net force it plans at each step along it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr

from cheetah3.diagrams.metrics import body_motion
from cheetah3.diagrams.rerun_frames import (
    FORCE_ARROW_SCALE,
    TIMELINE,
    blueprint,
    foot_positions,
    log_static_frame_styles,
    log_static_scene,
    send_poses,
)
from cheetah3.diagrams.runner import ScenarioRun
from cheetah3.diagrams.terrain import Terrain, ground_height, terrain_blocks
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import GRAVITY, JOINT_NAMES, LEG_NAMES, NUM_LEGS, RobotDescription
from cheetah3.robot.robot_state import (
    JOINT_POSITIONS,
    LINEAR_VELOCITY,
    POSITION,
    QUATERNION,
    roll_pitch_yaw,
    rotation_from_quaternion,
)
from cheetah3.signals import MpcPlanVector

FRAME_RATE = 30.0  # 3D frames a second of simulated time


def write_recording(
    run: ScenarioRun, description: RobotDescription, path: Path, terrain: Terrain | None = None
) -> Path:
    """Writes the rerun recording of `run` (of `description`'s robot, on
    `terrain`: flat ground if None) to `path`, with its blueprint."""
    recording = rr.RecordingStream("cheetah3")
    recording.save(str(path), default_blueprint=blueprint())
    terrain = Terrain() if terrain is None else terrain
    times, states = run.times, run.robot_states
    center = (float(np.mean(states[:, 4])), float(np.mean(states[:, 5]))) if len(states) else (0.0, 0.0)
    tree = log_static_scene(recording, description, terrain, center)
    send_poses(recording, tree, times, states)
    _send_velocity(recording, run)
    _send_attitude(recording, run, terrain)
    _send_feet(recording, run)
    joints = {"joint_torques": run.signals["joint_torques"], "joint_angles": states[:, JOINT_POSITIONS]}
    for prefix, values in joints.items():
        for name, column in zip(JOINT_NAMES, values.T):
            _series(recording, f"{prefix}/{name}", times, column)
    if "estimated_state" in run.signals:
        _send_estimate(recording, times, run.signals["estimated_state"], states)
    if run.mpc_records:
        _series(
            recording,
            "mpc/solve_time_ms",
            np.array([r.time for r in run.mpc_records]),
            np.array([r.solve_time * 1e3 for r in run.mpc_records]),
        )
    log_static_frame_styles(recording, description)
    _send_frames(recording, run, description)
    recording.flush()
    return path


def _series(recording: rr.RecordingStream, path: str, times: np.ndarray, values: np.ndarray) -> None:
    recording.send_columns(
        path,
        indexes=[rr.TimeColumn(TIMELINE, duration=times)],
        columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)),
    )


def _attitudes(states: np.ndarray) -> np.ndarray:
    """(n, 3) roll, pitch, yaw (rad) of robot states (n, 37)."""
    return np.array([roll_pitch_yaw(rotation_from_quaternion(q)) for q in states[:, QUATERNION]])


def _send_velocity(recording: rr.RecordingStream, run: ScenarioRun) -> None:
    """The command and the measured velocity in the body's heading frame
    (the yaw rate the heading's, as commanded), and omega_z beside it."""
    motion = body_motion(run)
    command = run.signals["command"]
    for i, name in enumerate(("vx", "vy", "yaw_rate")):
        _series(recording, f"velocity/command/{name}", run.times, command[:, i])
        _series(recording, f"velocity/measured/{name}", run.times, motion[name])
    _series(recording, "velocity/measured/omega_z", run.times, motion["omega_z"])


def _send_attitude(recording: rr.RecordingStream, run: ScenarioRun, terrain: Terrain) -> None:
    """Roll, pitch, and the body's height above the terrain against the command."""
    times, states = run.times, run.robot_states
    attitude = _attitudes(states)
    _series(recording, "attitude/roll", times, attitude[:, 0])
    _series(recording, "attitude/pitch", times, attitude[:, 1])
    blocks = terrain_blocks(terrain)
    ground = np.array([ground_height(terrain, x, y, blocks) for x, y in states[:, 4:6]])
    _series(recording, "attitude/height/measured", times, states[:, 6] - ground)
    _series(recording, "attitude/height/command", times, run.signals["command"][:, 3])


def _send_feet(recording: rr.RecordingStream, run: ScenarioRun) -> None:
    """Per foot: the ground's vertical force on it, the MPC's, and the
    detected and scheduled contact."""
    planned = run.signals["foot_forces"].reshape(-1, NUM_LEGS, 3)
    for leg, name in enumerate(LEG_NAMES):
        if len(run.contact_forces):
            _series(recording, f"feet/{name}/ground_force_z", run.contact_times, run.contact_forces[:, leg, 2])
        _series(recording, f"feet/{name}/planned_force_z", run.times, planned[:, leg, 2])
        _series(recording, f"feet/{name}/contact", run.times, run.signals["contact"][:, leg])
        _series(recording, f"feet/{name}/scheduled", run.times, run.signals["scheduled_contact"][:, leg])


def _send_estimate(recording: rr.RecordingStream, times: np.ndarray, estimate: np.ndarray, truth: np.ndarray) -> None:
    """The estimate's position, velocity and attitude against the truth's
    (where the truth is not the estimate itself, as on a robot)."""
    sources = {"estimate": estimate}
    if not np.array_equal(estimate, truth):
        sources["truth"] = truth
    for source, states in sources.items():
        quantities = {
            **{name: states[:, POSITION][:, i] for i, name in enumerate(("x", "y", "z"))},
            **{name: states[:, LINEAR_VELOCITY][:, i] for i, name in enumerate(("vx", "vy", "vz"))},
            **{name: column for name, column in zip(("roll", "pitch", "yaw"), _attitudes(states).T)},
        }
        for name, values in quantities.items():
            _series(recording, f"estimate/{name}/{source}", times, values)


def predicted_path(state: np.ndarray, time: float, plan: MpcPlanVector, mass: float) -> tuple[np.ndarray, np.ndarray]:
    """The body origin's path (m + 1, 3) from `state` at `time` under the
    plan's forces, from its step in force then to its horizon's end (the
    translation of the MPC's single rigid body, of `mass` kg, under them),
    and the net force (m, 3) of each of those steps (N, world)."""
    forces = plan.forces().reshape(-1, NUM_LEGS, 3)
    step = float(plan.step())
    start = float(plan.time())
    first = int(np.clip(np.floor((time - start) / step), 0, len(forces))) if np.isfinite(start) and step > 0 else 0
    position, velocity = state[POSITION].copy(), state[LINEAR_VELOCITY].copy()
    path = [position.copy()]
    gravity = np.array([0.0, 0.0, -GRAVITY])
    net = forces[first:].sum(axis=1)
    for force in net:
        acceleration = force / mass + gravity
        position = position + velocity * step + 0.5 * acceleration * step**2
        velocity = velocity + acceleration * step
        path.append(position.copy())
    return np.array(path), net


def _send_frames(recording: rr.RecordingStream, run: ScenarioRun, description: RobotDescription) -> None:
    """At FRAME_RATE, as columns: the feet and the forces on them (the
    MPC's, the contacts'), the MPC's predicted path and the net force it
    plans at each of its steps along it."""
    kinematics = LegKinematics(description)
    times, states = run.times, run.robot_states
    step = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
    frames = np.arange(0, len(times), max(1, int(round(1.0 / (FRAME_RATE * step)))))
    if len(frames) == 0:
        return
    index = [rr.TimeColumn(TIMELINE, duration=times[frames])]
    feet = np.array([foot_positions(kinematics, states[i]) for i in frames])
    by_frame = [NUM_LEGS] * len(frames)
    planned = run.signals["foot_forces"].reshape(-1, NUM_LEGS, 3)[frames]
    recording.send_columns(
        "world/feet", indexes=index, columns=rr.Points3D.columns(positions=feet.reshape(-1, 3)).partition(by_frame)
    )
    recording.send_columns(
        "world/mpc_forces",
        indexes=index,
        columns=rr.Arrows3D.columns(
            origins=feet.reshape(-1, 3), vectors=(planned * FORCE_ARROW_SCALE).reshape(-1, 3)
        ).partition(by_frame),
    )
    contact_index = {float(t): j for j, t in enumerate(run.contact_times)}
    with_contacts = [
        (k, contact_index[float(times[i])]) for k, i in enumerate(frames) if float(times[i]) in contact_index
    ]
    if with_contacts:
        rows, samples = (np.array(c) for c in zip(*with_contacts))
        points = np.where(np.isnan(run.contact_points[samples]), feet[rows], run.contact_points[samples])
        recording.send_columns(
            "world/contact_forces",
            indexes=[rr.TimeColumn(TIMELINE, duration=times[frames][rows])],
            columns=rr.Arrows3D.columns(
                origins=points.reshape(-1, 3), vectors=(run.contact_forces[samples] * FORCE_ARROW_SCALE).reshape(-1, 3)
            ).partition([NUM_LEGS] * len(rows)),
        )
    _send_predictions(recording, run, description, frames)


def _send_predictions(
    recording: rr.RecordingStream, run: ScenarioRun, description: RobotDescription, frames: np.ndarray
) -> None:
    """At the `frames` (sample indices) with a plan: the MPC's predicted
    path of the body and, at each of its steps, the net planned force."""
    plans = run.signals["plan"]
    horizon = MpcPlanVector.horizon_of(plans.shape[1])
    paths, forces, kept = [], [], []
    for i in frames:
        plan = MpcPlanVector(plans[i], horizon=horizon)
        if not np.isfinite(plan.time()):
            continue
        path, net = predicted_path(run.robot_states[i], float(run.times[i]), plan, description.total_mass)
        paths.append(path)
        forces.append(net)
        kept.append(i)
    if not kept:
        return
    index = [rr.TimeColumn(TIMELINE, duration=run.times[kept])]
    strips = rr.LineStrips3D.columns(strips=paths).partition([1] * len(kept))
    recording.send_columns("world/mpc/predicted_path", indexes=index, columns=strips)
    recording.send_columns(
        "world/mpc/planned_forces",
        indexes=index,
        columns=rr.Arrows3D.columns(
            origins=np.vstack([path[:-1] for path in paths]), vectors=np.vstack(forces) * FORCE_ARROW_SCALE
        ).partition([len(f) for f in forces]),
    )


__all__ = ["write_recording", "predicted_path", "FRAME_RATE"]
