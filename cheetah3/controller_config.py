"""Typed configuration of the controller: one set of gains and weights for
every gait. Loaded from YAML by `diagrams.scenario` with
`pydrake.common.yaml.yaml_load_typed`; the defaults are the paper's Table I
where the paper gives a value. Each field declares its unit, dimension and
range beside it (cheetah3.config_fields.setting), each type its rules
between fields (`check`); `cheetah3.config_fields.validate` applies both.
SwingConfig and StanceConfig are also the compiled core's structs of the
same names (CORE_STRUCTS, written by core/generate_config_structs.py), which
its leg control law reads: like cheetah3.estimation.estimation_config, this
module imports nothing but the standard library and configuration modules."""

import dataclasses
import math
import typing

from cheetah3.config_fields import FORCE, JOINT_DAMPING, LENGTH, LINEAR_DAMPING, RATE, TIME, is_multiple, setting
from cheetah3.estimation.estimation_config import ContactDetectionConfig, FilterNoise

SOLVERS = ("osqp", "clarabel")
LUMPED_INERTIAS = ("composite", "planted")  # MpcConfig.lumped_inertia
MPC_PLANNERS = ("in_loop", "process")  # MpcConfig.planner

# Q of the paper's Table I: Theta 1, z 50, yaw rate 1 (the table's name for
# omega_z), v 1 (roll, pitch, yaw, x, y, z, omega_x, omega_y, omega_z, vx,
# vy, vz)
TABLE_ONE_STATE_WEIGHTS = (1.0, 1.0, 1.0, 0.0, 0.0, 50.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0)


@dataclasses.dataclass
class MpcConfig:
    """Convex MPC settings (Sec. IV, Table I); why each default is what it is,
    with the runs that chose it: docs/controller.md, "Why these weights".

    horizon: k, prediction steps.
    step: the prediction step, which is also the update period (s); None
      takes each gait's own step (GaitTable.mpc_step, its period /
      segments: 33 ms for the trot), a number forces one step for every
      gait (rate studies). Beside other things (a gait's, the gait clock's
      timing) the same quantity is called mpc_step.
    solver: "osqp" or "clarabel".
    state_weights: the 12 diagonal entries of Q for (roll, pitch, yaw, x, y,
      z, omega_x, omega_y, omega_z, vx, vy, vz): Table I's
      (TABLE_ONE_STATE_WEIGHTS) but roll 5 and omega_x 0.05.
    force_weight: alpha of K = alpha I. mu, f_min, f_max: eq. 22-24.
    mass (kg), inertia (Ixx, Iyy, Izz, kg m^2): the lumped body; None takes
      them from the model at the standing pose, the inertia as
      lumped_inertia says: "composite" (the legs as if welded to the body)
      or "planted" (the inertia a moment on the body meets with the feet in
      stance at rest on the ground and the swinging legs turning with the
      body, cheetah3.robot.robot_description.planted_rigid_body: each MPC
      step's B_c on the inertia of that step's stance, LumpedBody.
      stance_inertias; the ANYmal C's forward trot rolled 4.6 deg on one
      inertia for all four feet planted, 2.7 on the stance's, 2.1 on the
      composite body, which stands less well).
    torque_limits: also bound each stance foot's force so that eq. 4 stays
      within what its actuators deliver at their present speed (a fraction
      torque_margin of the limit, with the present Jacobians). Off by default.
    planner: where the MPC plans, one of MPC_PLANNERS, the same in
      `simulate` and on `hardware`: "in_loop" (ConvexMpc, inside the
      control tick; deterministic) or "process" (AsynchronousMpc, in a
      process of its own beside the loop, as the paper's Fig. 2 runs it;
      its plans arrive when the process delivers them).
    latency (s): with the MPC in the loop, how long after its sample
      instant a plan reaches the leg controller
      (cheetah3.controller.plan_handover), a planner beside the loop
      modelled deterministically; 0 uses each plan from the next tick; with
      planner "process" a latency is an error. Not scaled to other robots.
    max_heading_error (rad): how far the held heading, integrated from the
      commanded yaw rate across plans, may lead or trail the measured yaw
      (cheetah3.mpc.reference_trajectory.held_heading); the reference's yaw
      rate turns the body back towards it. 0: no heading is held, the
      reference turns from the measured yaw at the commanded rate, as MIT's
      code does.
    heading_filter_cycles: the time constant, in cycles of the active gait,
      of the first-order filter the heading error (held heading less
      measured yaw) passes through across plans before the reference
      corrects it: a gait's yaw swings within each cycle (the rotary
      gallop's about +-2.5 deg in its 0.27 s), which the correction must
      not fight. 0: unfiltered. One cycle: on the 6 m/s gallop
      (gallop_fast_legs.yaml, sensor seeds 1 to 24) a prototype collapsed
      on 8 of 24 unfiltered, 5 on one cycle and 3 of 6 on two; as built,
      one cycle collapses 2 of 24 (1 since the swing law's fix of
      2cdc3b5), none falling (cheetah3.mpc.reference_trajectory).
    heading_correction_time (s): the reference's yaw rate adds the filtered
      heading error over this time (omega_z = commanded rate + error /
      time, the yaw from the measured one at that rate): 1 s; with 0.5 s
      the prototype's 6 m/s gallop collapsed on 4 of 4 seeds, with 2 s
      seed 3 fell. Not scaled to other robots.
    """

    # fields renamed, old name: new name (a file with the old one is told so)
    RENAMED: typing.ClassVar[dict[str, str]] = {"dt": "step"}

    horizon: int = setting(10, minimum=1)
    step: float | None = setting(None, unit="s", dimension=TIME, above=0.0, optional=True)
    solver: str = setting("osqp", choices=SOLVERS)
    state_weights: list[float] = setting(
        default_factory=lambda: [5.0, 1.0, 1.0, 0.0, 0.0, 50.0, 0.05, 0.0, 1.0, 1.0, 1.0, 1.0], length=12, minimum=0.0
    )
    force_weight: float = setting(1e-6, above=0.0)
    mu: float = setting(0.6, above=0.0)
    f_min: float = setting(10.0, unit="N", dimension=FORCE, minimum=0.0)
    f_max: float = setting(666.0, unit="N", dimension=FORCE, above=0.0)
    mass: float | None = setting(None, unit="kg", above=0.0, optional=True)
    inertia: list[float] | None = setting(None, unit="kg m^2", length=3, above=0.0, optional=True)
    lumped_inertia: str = setting("composite", choices=LUMPED_INERTIAS)
    torque_limits: bool = False
    torque_margin: float = setting(0.95, above=0.0, maximum=1.0)
    planner: str = setting("in_loop", choices=MPC_PLANNERS)
    latency: float = setting(0.0, unit="s", minimum=0.0, maximum=0.5)
    max_heading_error: float = setting(0.2, unit="rad", minimum=0.0, maximum=math.pi)
    heading_filter_cycles: float = setting(1.0, minimum=0.0, maximum=10.0)
    heading_correction_time: float = setting(1.0, unit="s", above=0.0)

    def check(self) -> None:
        """The rules between fields (validate() checks each field first)."""
        if not self.f_min < self.f_max:
            raise ValueError(f"f_min: must be below f_max ({self.f_max} N), got {self.f_min}")
        if self.latency > 0 and self.planner == "process":
            raise ValueError(
                f"latency: a simulated hand-over ({self.latency} s) models a planner beside the loop with the MPC in "
                "the loop (planner: in_loop); with planner: process the plans come as late as the process makes them"
            )


@dataclasses.dataclass
class SwingConfig:
    """Swing-leg control (eq. 1-3) and footstep placement (eq. 33).

    natural_frequency: omega of eq. 3 per body axis (rad/s); the gains are
    Kp = omega^2 Lambda_ii and Kd = 2 zeta omega Lambda_ii. 45 rad/s: at
    30 rad/s a 5 m/s gallop's swing feet trailed their references by 3-4 cm
    in height late in the swing, scuffed the ground and landed late, and
    staircases with 30 rad/s legs fell at 4-5 m/s; at 45 rad/s they held
    5 m/s in 8 of 8 and 6 m/s in 5 of 8, feet under the hips (40, 50,
    60 rad/s no better).
    damping_ratio: zeta.
    velocity_feedback_gain: k of the footstep correction k (v - v_cmd) (s),
    added to eq. 33 as in the MIT code. max_footstep_offset: clamp on the
    velocity terms of the footstep (m). swing_height: default apex height (m)
    when the gait table names none. raised_foot_depth: how far below its hip
    a leg that never touches down (3-legged gait) is held (m).
    touchdown_depth: how far below the ground the swing aims (m), so that a
    foot that lags its trajectory still lands on schedule. stance_width: the
    lateral distance between left and right footholds (m); None places the
    feet under the hips (0.346 m on the Cheetah 3). horizontal_fraction: the
    part of the swing in which the foot covers its horizontal travel, in
    (0, 1]; it then comes down over its foothold. 0.75 (measured on the
    cubic blend and 30 rad/s swing gains of before): a 3 m/s gallop held
    3.04 m/s with 9.3 deg pitch rms in 4 of 4 runs (1.0: 2.81-2.87 m/s,
    14-18 deg), and with 30 rad/s legs reached 4.5 m/s (1.0: 3.5 m/s), both
    on the 0.33 s transverse gallop of before; the default for every gait
    whose table names none (GaitTable.swing_horizontal_fraction; the rotary
    gallop's is 0.9). horizontal_ramp_fraction: the part of that travel's
    time, in (0, 0.5], over which the foot's horizontal speed ramps up, and
    again down (core/include/cheetah3/swing_trajectory.hpp).
    """

    natural_frequency: list[float] = setting(
        default_factory=lambda: [45.0, 45.0, 45.0], unit="rad/s", dimension=RATE, length=3, above=0.0
    )
    damping_ratio: float = setting(0.8, above=0.0)
    velocity_feedback_gain: float = setting(0.03, unit="s", dimension=TIME, minimum=0.0)
    max_footstep_offset: float = setting(0.3, unit="m", dimension=LENGTH, minimum=0.0)
    swing_height: float = setting(0.1, unit="m", dimension=LENGTH, above=0.0)
    raised_foot_depth: float = setting(0.25, unit="m", dimension=LENGTH, minimum=0.0)
    touchdown_depth: float = setting(0.0, unit="m", dimension=LENGTH, minimum=0.0)
    stance_width: float | None = setting(None, unit="m", dimension=LENGTH, minimum=0.0, maximum=0.6, optional=True)
    horizontal_fraction: float = setting(0.75, above=0.0, maximum=1.0)
    horizontal_ramp_fraction: float = setting(0.25, above=0.0, maximum=0.5)


@dataclasses.dataclass
class StanceConfig:
    """Stance-leg control (eq. 4) plus a Cartesian damping, foot_damping
    (N s/m), of each foot's velocity towards the one it has while it stands
    still (core/include/cheetah3/stance_leg_law.hpp), as the MIT code's stance gains
    do. 40 N s/m: without it a 3 m/s gallop fell in 1 of 4 runs (legs that
    left the ground before the end of their stance whipped round under
    eq. 4), with it in none of 8; 80 N s/m felled 2 of 4."""

    foot_damping: float = setting(40.0, unit="N s/m", dimension=LINEAR_DAMPING, minimum=0.0)


@dataclasses.dataclass
class ControllerConfig:
    """Everything the controller needs besides the robot model.
    fault_damping: the joint damping (N m s / rad) the leg controller holds
    when its state or plan is not finite."""

    mpc: MpcConfig = dataclasses.field(default_factory=MpcConfig)
    swing: SwingConfig = dataclasses.field(default_factory=SwingConfig)
    stance: StanceConfig = dataclasses.field(default_factory=StanceConfig)
    estimator: FilterNoise = dataclasses.field(default_factory=FilterNoise)
    contact_detection: ContactDetectionConfig = dataclasses.field(default_factory=ContactDetectionConfig)
    leg_control_period: float = setting(0.001, unit="s", above=0.0)
    fault_damping: float = setting(3.0, unit="N m s/rad", dimension=JOINT_DAMPING, minimum=0.0)

    def check(self) -> None:
        """The rules between fields (validate() checks each field first):
        the MPC's step, when fixed, a whole number of leg-control ticks."""
        if self.mpc.step is not None and not is_multiple(self.mpc.step, self.leg_control_period):
            raise ValueError(
                f"mpc.step: {self.mpc.step} s is not a multiple of leg_control_period {self.leg_control_period} s"
            )


# the configuration types the compiled core holds as structs of its own (the
# leg control law's, cheetah3/leg_control.hpp)
CORE_STRUCTS = (SwingConfig, StanceConfig)
