"""Stability of standing under the convex MPC, from its interior (no
constraint active) feedback law.

1. Single rigid body: the spectral radius of the closed loop (gravity, x, y
   and yaw modes removed) over MPC step and horizon, for the MPC model equal
   to the plant and for the paper's Table I body (43 kg, diag(0.41, 2.1,
   2.1)) controlling the model-derived Cheetah 3 body.
2. Full MultibodyPlant, sampled data: the plant and stance controller
   linearised at 1 ms with the foot forces as input, and the law evaluated
   once per MPC step and held (as ConvexMpc does). Its one-step transition
   matrix gives the step at which the loop loses stability, per horizon.
3. Simulations of standing, after a push, on each side of that step: the
   growth of the roll oscillation agrees with the analysis.

For every robot, StandingModel (the robot's own MPC configuration, the
plans handed on as the simulation diagram does) and simulated_mode_growth
(the flip mode's growth a step after a push) give the boundary that
analysis/standing_boundaries.py tabulates.

Writes stability.png. Radius >= 1: unstable.

  .venv/bin/python analysis/stability.py [--out out/stability] [--no-simulate]
      [--steps-ms 10 20 ...] [--horizons 1 2 ...]  (the sampled-data grid's)
"""

import argparse
import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cheetah3.controller_config import TABLE_ONE_STATE_WEIGHTS, MpcConfig  # noqa: E402
from cheetah3.diagrams.linearization import (  # noqa: E402
    ForceLinearization,
    StandingAnalysis,
    handed_over_closed_loop,
    linearize_standing,
    linearize_with_force_input,
    make_standing_analysis,
    sampled_data_closed_loop,
    settle,
)
from cheetah3.diagrams.scenario import Disturbance  # noqa: E402
from cheetah3.linearization.interior_feedback import NEUTRAL_STATES, interior_feedback  # noqa: E402
from cheetah3.linearization.single_rigid_body_system import rotation_from_euler_angles  # noqa: E402
from cheetah3.linearization.standing_controller import single_rigid_body_state  # noqa: E402
from cheetah3.mpc import single_rigid_body as srb  # noqa: E402
from cheetah3.mpc.lumped_body import LumpedBody  # noqa: E402
from cheetah3.mpc.plan_update import horizon_foot_positions  # noqa: E402
from cheetah3.mpc.reference_trajectory import reference_trajectory  # noqa: E402
from cheetah3.robot.leg_kinematics import LegKinematics  # noqa: E402
from cheetah3.robot.robot_description import FOOT_FRAME_NAMES, JOINT_NAMES, RobotDescription  # noqa: E402
from cheetah3.signals import OperatorCommandVector  # noqa: E402

STEPS = [0.01, 0.02, 0.033, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3]
HORIZONS = [1, 2, 3, 4, 6, 8, 10, 12, 16]
SAMPLED_STEPS_MS = [10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 120, 150, 200, 250, 300]
SAMPLED_HORIZONS = [1, 2, 4, 6, 10, 16]
PUSH = Disturbance(time=0.5, duration=0.1, force=[30.0, 30.0, 0.0])


def closed_loop_radius(model: LumpedBody, plant: LumpedBody, feet: np.ndarray, dt: float, horizon: int) -> float:
    """Spectral radius of the plant under the MPC law designed on `model`."""
    config = MpcConfig(horizon=horizon)
    law = interior_feedback(config, model.mass, model.inertia, feet, np.ones((horizon, 4)), dt)
    A, B = srb.model(0.0, feet, plant.mass, plant.inertia, dt)
    keep = [i for i in range(srb.STATE_SIZE) if i not in NEUTRAL_STATES]
    closed = (A - B @ law.K)[np.ix_(keep, keep)]
    return float(np.max(np.abs(np.linalg.eigvals(closed))))


def standing_feet(description: RobotDescription, body: LumpedBody) -> np.ndarray:
    """(4, 3) foot positions from the CoM when standing at the robot's height (m)."""
    standing = description.standing_joint_positions(description.nominal_body_height)
    return LegKinematics(description).foot_positions(standing) - body.center_of_mass


def _config(horizon: int, state_weights: list[float] | None, base: MpcConfig | None = None) -> MpcConfig:
    config = dataclasses.replace(base or MpcConfig(), horizon=horizon)
    if state_weights is not None:
        config.state_weights = list(state_weights)
    return config


def flip_mode(
    linear: ForceLinearization,
    body: LumpedBody,
    feet: np.ndarray,
    step_ms: int,
    horizon: int,
    state_weights: list[float] | None = None,
    config: MpcConfig | None = None,
) -> float:
    """The most negative real eigenvalue of the sampled-data loop over one
    MPC step (the period-2 sway that grows when the step is too long); 0 if
    the loop has none. state_weights: Q of the law (None: the config's);
    config: the rest of the law's settings (None: MpcConfig's defaults,
    the Cheetah 3's; another robot's are scaled, StandingModel.config)."""
    mode = standing_mode(linear, body, feet, step_ms, _config(horizon, state_weights, config))
    return float(np.real(mode.eigenvalue))


def flip_boundary(
    linear: ForceLinearization,
    body: LumpedBody,
    feet: np.ndarray,
    horizon: int,
    low: int,
    high: int,
    state_weights: list[float] | None = None,
    config: MpcConfig | None = None,
) -> int:
    """The shortest MPC step (whole ms, in (low, high]) at which the flip
    mode leaves the unit circle, by bisection (low stable, high unstable)."""
    while high - low > 1:
        middle = (low + high) // 2
        if flip_mode(linear, body, feet, middle, horizon, state_weights, config) < -1.0:
            high = middle
        else:
            low = middle
    return high


class MpcLaw:
    """The MPC's unconstrained law as the simulation diagram evaluates it,
    on the state x of the analysis plant (RPY base, 36): the single rigid
    body state from x, the feet's lever arms as ForcePlanUpdate gives them
    (plan_update.horizon_foot_positions: from the CoM of each step, the
    present one and then the reference's, to the feet p_foot,i(q), world
    frame, the planted feet where the plant has them), and the
    reference of Sec. IV-B (cheetah3.mpc.reference_trajectory: standing,
    its x, y and yaw the measured ones: the held heading acts through the
    filtered heading error, the controller's memory, which the law of an
    instant holds at the settled state's, none), solved without active
    constraints (cheetah3.linearization.interior_feedback: the core's
    condensed cost and gradient maps, the MPC's own, its frame turned by the
    measured yaw). With fixed feet and a fixed reference the law would be
    linear in the body state; here the forces also move with r_i and with
    the reference: a body shifted over its planted feet gets the forces
    that hold it there (mg times the shift of roll moment otherwise left to
    the roll feedback). gains() differentiates it at the settled state."""

    def __init__(self, analysis: StandingAnalysis, settled_state: np.ndarray, body: LumpedBody, config: MpcConfig):
        self._plant = analysis.plant
        self._context = self._plant.CreateDefaultContext()
        self._feet = [self._plant.GetFrameByName(name) for name in FOOT_FRAME_NAMES]
        self.settled_state = np.asarray(settled_state, dtype=float)
        self._body = body
        self._config = config
        self._body_height = analysis.description.nominal_body_height
        self._gains: dict[tuple, np.ndarray] = {}  # gains() by its arguments: each the same wherever asked

    def forces(self, x: np.ndarray, step_ms: int, step: int = 0) -> np.ndarray:
        """(12,) the plan's forces of horizon step `step` at plant state x (N, world frame)."""
        plant, context, config = self._plant, self._context, self._config
        plant.SetPositionsAndVelocities(context, x)
        x0 = single_rigid_body_state(x, plant.num_positions(), self._body.center_of_mass)
        world = plant.world_frame()
        feet = np.array([plant.CalcPointsPositions(context, foot, np.zeros(3), world)[:, 0] for foot in self._feet])
        dt = step_ms / 1e3
        rotation = rotation_from_euler_angles(*x0[srb.ORIENTATION])
        command = OperatorCommandVector.of(body_height=self._body_height)
        heading = float(x0[srb.ORIENTATION.start + 2])
        com_height = float((rotation @ self._body.center_of_mass)[2])
        reference = reference_trajectory(x0, command, dt, config.horizon, com_height_offset=com_height)
        schedule = np.ones((config.horizon, 4))
        # the feet's lever arms as ForcePlanUpdate gives them: from the CoM of each step
        com_positions = np.vstack([x0[srb.COM_POSITION], reference[:-1, srb.COM_POSITION]])
        relative = horizon_foot_positions(feet, feet, schedule, com_positions)
        body = self._body
        law = interior_feedback(config, body.mass, body.inertia, relative, schedule, dt, yaw=heading, step=step)
        return -law.K @ x0 + law.K_ref @ reference.ravel()

    def gains(self, step_ms: int, step: int = 0, increment: float = 1e-6) -> np.ndarray:
        """(12, 36) G with f ~ f(x*) - G (x - x*) at the settled state x*,
        by central differences (computed once for each step_ms, step and
        increment: a boundary's search, the mode there and the ideal hold's
        search ask for the same steps again)."""
        key = (step_ms, step, increment)
        if key not in self._gains:
            self._gains[key] = self._differentiate(step_ms, step, increment)
        return self._gains[key].copy()

    def _differentiate(self, step_ms: int, step: int, increment: float) -> np.ndarray:
        columns = []
        for index in range(len(self.settled_state)):
            dx = np.zeros_like(self.settled_state)
            dx[index] = increment
            ahead = self.forces(self.settled_state + dx, step_ms, step)
            behind = self.forces(self.settled_state - dx, step_ms, step)
            columns.append(-(ahead - behind) / (2.0 * increment))
        return np.stack(columns, axis=1)


# |eigenvalue - 1| below which a mode of MpcLaw's loop counts as neutral:
# x, y and yaw make a repeated eigenvalue 1 whose eigenvectors the
# computation mixes with the posture, split off 1 by up to 3e-7 (the
# Cheetah 3 at 88 ms: 1 + 5e-8, turning 6e-5 deg a step)
NEUTRAL_TOLERANCE = 1e-5

SRB_NAMES = ("roll", "pitch", "yaw", "x", "y", "z", "roll rate", "pitch rate", "yaw rate", "vx", "vy", "vz")


@dataclasses.dataclass(frozen=True)
class StandingMode:
    """The mode of the sampled-data loop at one MPC step that decides its
    stability: its eigenvalue (0 when the loop has none to choose) and the
    body coordinate (SRB_NAMES) that moves most in it, among the angles and
    the height (the coordinate a simulation measures it on)."""

    eigenvalue: float | complex
    coordinate: str

    @property
    def unstable(self) -> bool:
        """Outside the unit circle."""
        return abs(self.eigenvalue) > 1.0

    @property
    def angle(self) -> float:
        """How far it turns a step (deg, 0 to 180; 180: a flip, changing sign every step)."""
        return float(abs(np.degrees(np.angle(self.eigenvalue))))

    @property
    def kind(self) -> str:
        """ "flip" (turning more than 90 deg a step, the sway at half the MPC's
        rate) or "slow" (a slow oscillation or divergence over many steps),
        which the simulation measures differently (simulated_mode_growth)."""
        return "flip" if self.angle > 90.0 else "slow"


def standing_mode(
    linear: ForceLinearization,
    body: LumpedBody,
    feet: np.ndarray,
    step_ms: int,
    config: MpcConfig,
    handover: bool = False,
    law: MpcLaw | None = None,
) -> StandingMode:
    """The mode of the full plant under the MPC's law evaluated once per
    MPC step of step_ms that decides its stability: held from its sample
    instant (handover False, the ideal zero-order hold), or handed on as the
    simulation diagram does (handed_over_closed_loop: two ticks late, the
    last tick of a step on the plan's second step).

    law: the MPC's law as the simulation evaluates it (MpcLaw: the feet and
    the reference moving with the state); the mode is then the largest one
    but those that move where the robot stands more than its posture (x, y
    and yaw, which nothing feeds back: eigenvalue 1; and the linearised
    contact's creep of the feet, 1.0014 a 6 ms step on the Go1, which the
    simulation does not show). None: the law on the fixed
    standing feet `feet` with a fixed reference; its mode is the largest
    oscillating one with the handover (complex or negative real), the most
    negative real one without: its positive real modes include slow
    divergences that the fixed feet make and the simulation does not have
    (on the Go1's planted body 1.013 a 13 ms step, 1.21 at 150 ms)."""
    dt = step_ms / 1e3
    if law is not None:
        first, second = law.gains(step_ms), (law.gains(step_ms, step=1) if handover else None)
    else:
        schedule = np.ones((config.horizon, 4))
        first = interior_feedback(config, body.mass, body.inertia, feet, schedule, dt).K
        second = interior_feedback(config, body.mass, body.inertia, feet, schedule, dt, step=1).K if handover else None
    loop = (
        handed_over_closed_loop(linear, first, second, dt) if handover else sampled_data_closed_loop(linear, first, dt)
    )
    eigenvalues, vectors = np.linalg.eig(loop)
    real = np.abs(eigenvalues.imag) < 1e-6  # a split neutral pair: 2.5e-8
    lever = np.linalg.norm(feet[:, :2], axis=1).mean()  # an angle's motion at the feet, as a length
    motion = np.abs(linear.C @ vectors[: len(linear.A)]) * np.array([lever, lever, lever, 1, 1, 1] + [0] * 7)[:, None]
    if law is not None:
        placement = real & (eigenvalues.real > 0.0) & (motion[[0, 1, 5]].max(axis=0) < motion[[2, 3, 4]].max(axis=0))
        neutral = np.abs(eigenvalues - 1.0) < NEUTRAL_TOLERANCE
        candidates = np.flatnonzero(~(placement | neutral))
        index = candidates[np.argmax(np.abs(eigenvalues[candidates]))] if len(candidates) else None
    elif handover:
        candidates = np.flatnonzero(~(real & (eigenvalues.real > 0.0)))
        index = candidates[np.argmax(np.abs(eigenvalues[candidates]))] if len(candidates) else None
    else:
        candidates = np.flatnonzero(real & (eigenvalues.real < 0.0))
        index = candidates[np.argmin(eigenvalues.real[candidates])] if len(candidates) else None
    if index is None:
        return StandingMode(0.0, "roll")
    moves = {coordinate: motion[coordinate, index] for coordinate in (0, 1, 5)}
    value = eigenvalues[index]
    eigenvalue = float(value.real) if abs(value.imag) < 1e-6 else complex(value)
    return StandingMode(eigenvalue, SRB_NAMES[max(moves, key=moves.get)])


@dataclasses.dataclass
class StandingModel:
    """A robot standing on flat ground for the sampled-data analysis: its
    MPC configuration (the Cheetah 3's scaled to it, with its robot file's
    fields: what a scenario on it runs), the full plant linearised with the
    foot forces as input, the MPC's lumped body and the feet from its CoM."""

    robot: str
    config: MpcConfig
    linear: ForceLinearization
    body: LumpedBody
    feet: np.ndarray
    law: MpcLaw

    def mode(self, step_ms: int, handover: bool = True) -> StandingMode:
        """The deciding mode at an MPC step of step_ms under the law as the
        simulation evaluates it (standing_mode with MpcLaw)."""
        return standing_mode(self.linear, self.body, self.feet, step_ms, self.config, handover, self.law)

    def boundary(self, low: int = 4, high: int = 400, handover: bool = True) -> int | None:
        """The shortest MPC step (whole ms, in (low, high]) whose mode is
        outside the unit circle, by bisection (low taken as inside); None
        when even `high` is inside."""
        if not self.mode(high, handover).unstable:
            return None
        while high - low > 1:
            middle = (low + high) // 2
            low, high = (low, middle) if self.mode(middle, handover).unstable else (middle, high)
        return high


def standing_model(robot: str, lumped_inertia: str | None = None, settle_time: float = 2.0) -> StandingModel:
    """The StandingModel of `robot` (a robot name or robot file), its MPC's
    lumped inertia the robot's own or `lumped_inertia`."""
    from cheetah3.diagrams.scenario import Scenario

    scenario = Scenario.for_robot(robot)
    description = scenario.robot_description()
    config = scenario.controller.mpc
    if lumped_inertia is not None:
        config.lumped_inertia = lumped_inertia
    analysis = make_standing_analysis(description, config, force_input=True)
    settled = settle(analysis, settle_time)
    linear = linearize_with_force_input(analysis, settled)
    body = LumpedBody.from_model(description, config)
    state = analysis.plant.GetPositionsAndVelocities(analysis.plant.GetMyContextFromRoot(settled))
    return StandingModel(
        robot, config, linear, body, standing_feet(description, body), MpcLaw(analysis, state, body, config)
    )


def standing_roll_growth(
    step_ms: int, horizon: int, seconds: float = 4.0, state_weights: list[float] | None = None
) -> tuple[float, bool, float]:
    """Simulates standing with a push at 0.5 s; returns the ratio of the
    roll oscillation's rms in the last second to its rms from 1 to 2 s
    (< 1: it dies out), whether the robot fell, and that last rms (deg)."""
    from cheetah3.diagrams.metrics import body_motion
    from cheetah3.diagrams.runner import build_diagram, run_diagram
    from cheetah3.diagrams.scenario import Scenario

    scenario = Scenario.for_robot(
        duration=seconds, state_source="ground_truth", disturbances=[dataclasses.replace(PUSH)]
    )
    scenario.controller.mpc.step, scenario.controller.mpc.horizon = step_ms / 1e3, horizon
    if state_weights is not None:
        scenario.controller.mpc.state_weights = list(state_weights)
    run = run_diagram(build_diagram(scenario))
    motion = body_motion(run)
    roll, times = motion["roll"] - np.mean(motion["roll"][motion["time"] < 0.5]), motion["time"]
    early = roll[(times >= 1.0) & (times < 2.0)]
    late = roll[times >= times[-1] - 1.0]
    growth = float(np.sqrt(np.mean(late**2)) / max(np.sqrt(np.mean(early**2)), 1e-9))
    return growth, run.fell, float(np.degrees(np.sqrt(np.mean(late**2))))


PUSH_SPEED = 0.05  # m/s: the push's impulse over the robot's mass, along x and y
PUSH_TIME = 0.2  # s: early, before a mode growing from the start has left the linear range
PUSH_DURATION = 0.02  # s
GROWTH_STEPS = 60  # MPC steps after the push; the mode's growth is fitted over the later half
LINEAR_RANGE = {"roll": 0.02, "pitch": 0.02, "z": 0.2}  # deg, deg, mm: the fit stops where the mode reaches it
# A slow mode (StandingMode.kind): the steps are long, the MPC answers a push
# late and the body moves far (the Go1 planted at 150 ms rolled to 24 deg
# after the flip's push), so a hundredth of that push, and samples over a
# good part of its oscillation (4 deg a step there: 90 steps a period).
SLOW_PUSH_SPEED = PUSH_SPEED / 100
SLOW_GROWTH_STEPS = 120


def standing_scenario(
    robot: str, step_ms: int, duration: float, lumped_inertia: str | None = None, push_speed: float = PUSH_SPEED
):
    """The scenario of a push while standing: `robot` on ground truth,
    logged every plant step, pushed at PUSH_TIME by push_speed of velocity
    in x and y over PUSH_DURATION, its MPC step step_ms (and its MPC's
    lumped inertia the robot's own, or `lumped_inertia`)."""
    from cheetah3.diagrams.scenario import Scenario

    mass = Scenario.for_robot(robot).robot_description().total_mass
    force = round(mass * push_speed / PUSH_DURATION, 3)
    push = Disturbance(time=PUSH_TIME, duration=PUSH_DURATION, force=[force, force, 0.0])
    scenario = Scenario.for_robot(
        robot, duration=duration, log_period=0.001, state_source="ground_truth", disturbances=[push]
    )
    scenario.controller.mpc.step = step_ms / 1e3
    if lumped_inertia is not None:
        scenario.controller.mpc.lumped_inertia = lumped_inertia
    return scenario


def alternating_amplitude(values: np.ndarray) -> np.ndarray:
    """Per MPC sample, the amplitude of the part of `values` (one a sample)
    that changes sign every sample: the fourth difference over 16, which
    passes (-1)^k whole and a mode decaying by lambda a sample by
    ((1 - lambda) / 2)^4 (6e-7 at 0.94: the slow sway of the body over its
    feet, a thousand times the flip after a push, would hide it)."""
    values = np.asarray(values, dtype=float)
    return np.abs(values[4:] - 4.0 * values[3:-1] + 6.0 * values[2:-2] - 4.0 * values[1:-3] + values[:-4]) / 16.0


def slow_mode_root(values: np.ndarray) -> complex:
    """The root of the slow mode in `values` (one a sample, the fast modes
    died out): its first differences (which drop a constant offset) fitted
    to d_k+2 = p d_k+1 + q d_k by least squares, the root of z^2 - p z - q
    of the largest modulus (a slow oscillation lambda, conj(lambda), or a
    real divergence or decay)."""
    differences = np.diff(np.asarray(values, dtype=float))
    history = np.stack([differences[1:-1], differences[:-2]], axis=1)
    (p, q), *_ = np.linalg.lstsq(history, differences[2:], rcond=None)
    roots = np.roots([1.0, -p, -q])
    return complex(roots[np.argmax(np.abs(roots))])


def _later_half_in_range(amplitude: np.ndarray, limit: float) -> np.ndarray:
    """The later half of the longest run of consecutive samples at most
    `limit` (a growing mode leaves the range, a decaying one enters it)."""
    inside = np.append(amplitude <= limit, False)
    best, start = (0, 0), None
    for index, flag in enumerate(inside):
        if flag and start is None:
            start = index
        elif not flag and start is not None:
            best = max(best, (index - start, start))
            start = None
    length, first = best
    return amplitude[first + length // 2 : first + length]


def simulated_mode_growth(
    robot: str,
    step_ms: int,
    coordinate: str = "roll",
    lumped_inertia: str | None = None,
    steps: int | None = None,
    kind: str = "flip",
) -> dict:
    """The simulation's measure of the mode the analysis names
    (StandingMode.kind), to hold the analysis to. A slow mode: pushed by
    SLOW_PUSH_SPEED, `coordinate` at the MPC's sample instants for
    SLOW_GROWTH_STEPS, and its later half's slow_mode_root: growth_per_step
    its modulus (also its angle a step, deg). The flip mode:
    standing on ground truth at an MPC step of step_ms, pushed
    (standing_scenario); the mode's amplitude on `coordinate` (roll,
    pitch or z) at the MPC's sample instants (alternating_amplitude), from
    the second sample after the push for `steps` samples or until it
    reaches LINEAR_RANGE; `growth_per_step` is the exponential of the slope
    of its logarithm (least squares) over the later half of those samples
    within the longest stretch inside LINEAR_RANGE (the earlier half lets
    the other modes the push excites die out, so
    that what is left is the slowest-decaying or a growing mode; the flip
    where the analysis puts the boundary), comparable with the analysis's
    |eigenvalue|: above 1 the mode grows and standing has lost its
    stability; where the flip starts beyond twice LINEAR_RANGE, measured
    again with the push scaled to start it at half of it. A fall counts as
    infinite growth. Also returns whether the
    robot fell, the samples fitted and the first and last amplitudes."""
    from cheetah3.diagrams.metrics import body_motion
    from cheetah3.diagrams.runner import build_diagram, run_diagram

    if kind not in ("flip", "slow"):
        raise ValueError(f"unknown mode kind {kind!r}: flip or slow")
    slow = kind == "slow"
    steps = steps if steps is not None else (SLOW_GROWTH_STEPS if slow else GROWTH_STEPS)
    step = step_ms / 1e3
    start = PUSH_TIME + PUSH_DURATION + step
    duration = round(start + (steps + 3) * step, 3)
    first = int(np.ceil(start / step - 1e-9))  # the MPC samples at whole multiples of its step

    def sampled(push: float) -> tuple[object, np.ndarray]:
        run = run_diagram(build_diagram(standing_scenario(robot, step_ms, duration, lumped_inertia, push)))
        motion = body_motion(run)
        series = {"roll": np.degrees(motion["roll"]), "pitch": np.degrees(motion["pitch"]), "z": 1e3 * motion["height"]}
        samples = np.searchsorted(motion["time"], step * np.arange(first - 4, first + steps) - 1e-6)
        return run, series[coordinate][samples[samples < len(motion["time"])]]

    run, values = sampled(SLOW_PUSH_SPEED if slow else PUSH_SPEED)
    opening = alternating_amplitude(values)[0] if not slow else 0.0
    if opening > 2.0 * LINEAR_RANGE[coordinate]:
        # a long step answers the push late: the flip starts beyond its linear
        # range (the ANYmal C planted at 120 ms: 0.08 deg), so again with the
        # push scaled to start it at half that range
        run, values = sampled(PUSH_SPEED * 0.5 * LINEAR_RANGE[coordinate] / opening)
    if slow:
        later = values[len(values) // 2 :]
        root = slow_mode_root(later) if not run.fell else complex(np.inf)
        return {
            "growth_per_step": float(abs(root)),
            "angle_deg": float(abs(np.degrees(np.angle(root)))) if np.isfinite(abs(root)) else float("nan"),
            "fell": bool(run.fell),
            "fitted_samples": int(len(later)),
            "first_amplitude": float(np.ptp(values[: len(values) // 2])),
            "last_amplitude": float(np.ptp(later)),
        }
    amplitude = alternating_amplitude(values)
    fitted = _later_half_in_range(amplitude, LINEAR_RANGE[coordinate])
    if run.fell:
        growth = float("inf")
    elif len(fitted) < 4:
        growth = float(amplitude[-1] / amplitude[0]) ** (1.0 / max(len(amplitude) - 1, 1))
    else:
        growth = float(np.exp(np.polyfit(np.arange(len(fitted)), np.log(np.maximum(fitted, 1e-12)), 1)[0]))
    return {
        "growth_per_step": growth,
        "fell": bool(run.fell),
        "fitted_samples": int(len(fitted)),
        "first_amplitude": float(amplitude[0]),
        "last_amplitude": float(amplitude[-1]),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/stability")
    parser.add_argument("--no-simulate", action="store_true", help="skip the confirming simulations")
    parser.add_argument(
        "--steps-ms", type=int, nargs="+", default=SAMPLED_STEPS_MS, help="the sampled-data analysis' MPC steps (ms)"
    )
    parser.add_argument("--horizons", type=int, nargs="+", default=SAMPLED_HORIZONS, help="and its horizons")
    args = parser.parse_args(argv)
    steps_ms, sampled_horizons = sorted(args.steps_ms), sorted(args.horizons)
    description = RobotDescription.from_robot("cheetah3")
    plant = LumpedBody.from_model(description, MpcConfig())
    table_one = LumpedBody.from_model(description, MpcConfig(mass=43.0, inertia=[0.41, 2.1, 2.1]))
    feet = standing_feet(description, plant)
    grids = {}
    for label, model in (("model = plant", plant), ("Table I model", table_one)):
        grid = np.array([[closed_loop_radius(model, plant, feet, dt, k) for k in HORIZONS] for dt in STEPS])
        grids[label] = (grid, [f"{dt * 1e3:.0f}" for dt in STEPS], HORIZONS)
        print(f"\nspectral radius, {label} (rows: MPC step in ms; columns: horizon)")
        print("  step " + "".join(f"{k:>7}" for k in HORIZONS))
        for dt, row in zip(STEPS, grid):
            print(f"{dt * 1e3:6.0f} " + "".join(f"{r:7.3f}" for r in row))
        unstable = [(dt, k) for dt, row in zip(STEPS, grid) for k, r in zip(HORIZONS, row) if r >= 1.0]
        print(f"  unstable (step ms, horizon): {[(round(d * 1e3), k) for d, k in unstable] or 'none'}")
    print("\nfull MultibodyPlant (1 ms, SAP) standing under the stance controller with the MPC law (33 ms, k 10):")
    analysis = make_standing_analysis(description)
    context = settle(analysis, 2.0)
    A = linearize_standing(analysis, context).A()
    eigenvalues, vectors = np.linalg.eig(A)
    names = ["roll", "pitch", "yaw", "x", "y", "z"] + [f"{joint}" for joint in JOINT_NAMES]
    names += [f"d/dt {name}" for name in names]
    for i in np.argsort(-np.abs(eigenvalues))[:8]:
        vector = np.real(vectors[:, i]) / np.max(np.abs(vectors[:, i]))
        dominant = ", ".join(f"{names[j]} {vector[j]:+.2f}" for j in np.argsort(-np.abs(vector))[:4])
        rate = np.log(np.abs(eigenvalues[i])) / 1e-3
        print(f"  |lambda| {np.abs(eigenvalues[i]):.6f} (growth {rate:+.2f} 1/s): {dominant}")

    force_analysis = make_standing_analysis(description, force_input=True)
    linear = linearize_with_force_input(force_analysis, settle(force_analysis, 2.0))
    creep = np.max(np.abs(np.linalg.eigvals(linear.A)))
    for label, weights in (("the default Q", None), ("Table I's Q", TABLE_ONE_STATE_WEIGHTS)):
        print(f"\nfull MultibodyPlant, sampled data, {label}: the law evaluated once per MPC step and held")
        flips = np.array(
            [[flip_mode(linear, plant, feet, ms, k, weights) for k in sampled_horizons] for ms in steps_ms]
        )
        print("  flip-mode eigenvalue (rows: MPC step in ms; columns: horizon; below -1: unstable)")
        print("  step " + "".join(f"{k:>8}" for k in sampled_horizons))
        for ms, row in zip(steps_ms, flips):
            print(f"{ms:6d} " + "".join(f"{r:8.3f}" for r in row))
        boundaries = {}
        for column, horizon in enumerate(sampled_horizons):
            unstable = [ms for ms, value in zip(steps_ms, flips[:, column]) if value < -1.0]
            stable = [
                ms for ms, value in zip(steps_ms, flips[:, column]) if value >= -1.0 and ms < min(unstable, default=0)
            ]
            if unstable and stable:
                boundaries[horizon] = flip_boundary(linear, plant, feet, horizon, max(stable), min(unstable), weights)
        lost = ", ".join(f"horizon {k}: {ms}" for k, ms in boundaries.items())
        print(f"  stability lost from an MPC step of (ms): {lost}")
        print(f"  (open loop, 1 ms: largest |lambda| {creep:.6f}, the slow foot-creep modes, present at every step)")
        grids[f"sampled data, {label}: flip mode"] = (np.abs(flips), steps_ms, sampled_horizons)
        if not args.no_simulate and 10 in boundaries:
            print(f"  simulated standing after a 3 N s push (ground truth), horizon 10, {label}:")
            print("  roll growth (rms of the last second over rms from 1 to 2 s; below 1: it dies out)")
            for ms in (boundaries[10] - 15, boundaries[10] - 5, boundaries[10] + 5, boundaries[10] + 15):
                growth, fell, late = standing_roll_growth(ms, 10, state_weights=weights)
                side = "stable" if ms < boundaries[10] else "unstable"
                fall = "  fell" if fell else ""
                print(f"  {ms:4d} ms (analysis: {side:8s}): growth {growth:6.2f}, last rms {late:5.2f} deg{fall}")

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    figure, axes = plt.subplots(1, len(grids), figsize=(20, 4.5))
    for axis, (label, (grid, steps, horizons)) in zip(axes, grids.items()):
        image = axis.imshow(grid, origin="lower", cmap="viridis", vmin=0, vmax=max(1.0, grid.max()))
        axis.contour(grid, levels=[1.0], colors="red")
        axis.set_xticks(range(len(horizons)), horizons)
        axis.set_yticks(range(len(steps)), steps)
        axis.set_xlabel("horizon (steps)")
        axis.set_ylabel("MPC step (ms)")
        axis.set_title(label)
        figure.colorbar(image, ax=axis, label="spectral radius")
    figure.suptitle("Standing closed loop under the unconstrained MPC law (red: |lambda| = 1)")
    figure.tight_layout()
    figure.savefig(out / "stability.png", dpi=100)
    print(f"\nwrote {out}/stability.png")


if __name__ == "__main__":
    main()
