"""LegController: the 1 kHz tick of the legs, computed by the compiled core
(cheetah3._core.LegController): the active gait's schedule at this instant,
contact detection on it, then per leg swing control (eq. 1-3) or
ground-force control (eq. 4) of the MPC's planned force.

Contact detection (cheetah3.estimation.contact_detection) fuses the gait
schedule, the foot heights and the joint torques, per leg, every tick:
  * scheduled stance: the foot is down once the fused probability passes
    one half; until then it is late, keeps moving down at
    late_touchdown_speed from where its swing target was, and is put down
    anyway once it has searched max_extension below its foothold; a foot
    that is down and then found well above the ground with no force under it
    (with early_liftoff) has lifted off early, and is up again until it lands;
  * scheduled swing: the foot is up, unless (with early_touchdown) from
    swing phase early_phase on and between early_min_height and early_height
    above the ground plane the fused probability passes one half;
  * either decision holds until the schedule itself changes.
The ground plane z = a + b x + c y (world) goes through the contact points of
the feet where they last stood, loaded and still.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from cheetah3 import _core
from cheetah3.controller_config import ControllerConfig
from cheetah3.core_structs import core_struct
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import GRAVITY, NUM_JOINTS, NUM_LEGS, RobotDescription
from cheetah3.robot.robot_state import JOINT_VELOCITIES, ROBOT_STATE_SIZE
from cheetah3.signals import DetectorStateVector, GaitTimingVector, LegStateVector, MpcPlanVector, TickMemoryVector
from cheetah3.state_groups import DeclaresState
from cheetah3.witness_functions import WithoutWitnessFunctions

# what the leg controller's memory holds (cheetah3.state_groups); the fields
# not named are decisions (contact, schedule, phase, flags)
LEG_STATE_HELD = {"probability": "probability", "ground_plane": "ground_plane"}
TICK_MEMORY_HELD = {
    "liftoff": "world_points",
    "detector": (
        DetectorStateVector,
        {
            "probability": "probability",
            "stood": "world_points",
            "plane": "ground_plane",
            "velocity": "joint_speed",
            "acceleration": "joint_acceleration",
        },
    ),
}


def initial_leg_state() -> np.ndarray:
    """The legs' state (LegStateVector) before the first tick: a robot
    starts standing, every foot down and mid-stance, on level ground at z = 0."""
    legs = LegStateVector()
    legs.set_contact(1.0)
    legs.set_scheduled(1.0)
    legs.set_phase(0.5)
    return legs.value()


def leg_control_config(description: RobotDescription, config: ControllerConfig) -> _core.LegControlConfig:
    """What the core's swing and stance law (eq. 1-4) is built from, for a
    robot and controller configuration (the law the leg controller's tick
    applies: `_core.LegControlLaw(kinematics.core, leg_control_config(...))`)."""
    law = _core.LegControlConfig()
    law.swing = core_struct(config.swing)
    law.stance = core_struct(config.stance)
    law.contact_detection = core_struct(config.contact_detection)
    law.period = config.leg_control_period
    law.gravity = GRAVITY
    law.effort_limits = description.effort_limits
    law.hip_positions = description.hip_positions
    return law


class LegController(DeclaresState, WithoutWitnessFunctions, LeafSystem):
    """Input ports:
      robot_state (RobotStateVector): the estimate (or ground truth).
      gait_timing (GaitTimingVector): GaitClock's timing of the active gait.
      plan (MpcPlanVector of the horizon k): the force plan of the MPC's k
        steps (world-frame GRFs on the robot) and the footholds it planned
        with (world frame, foot-sphere centres), stamped with when it was
        sampled and its step; the tick applies the forces of the step it
        falls in.
      measured_torques (12): the torques the leg motors apply (N m: measured,
        from the motor currents; in simulation what the actuator model
        delivers), for the contact detector's foot-force estimate.
    Output ports:
      joint_torques (12): canonical joint order (N m), held for one period,
        clipped to the model's effort limits.
      leg_state (LegStateVector): per leg the detected contact, the
        schedule's phase and contact, the surprise (+1 a foot down early, -1
        late or lifted off early, 0 on schedule), the fused contact
        probability; then the ground plane (a, b, c).
      swing_targets (12): world-frame swing-foot position references (m);
        the foot's current position for legs in stance.
      foot_forces (12): the plan's forces of the current MPC step (N).

    A tick whose robot state or plan is not finite, or whose law's torques
    are not (a finite state beyond its arithmetic), never reaches the
    motors: the joints are held damped (config.fault_damping times the joint
    speeds that are known) and the tick is counted (`non_finite_ticks`).

    State: those outputs, and each foot's lift-off point and last contact
    with the detector's memory (TickMemoryVector: its decisions, where each
    foot last stood, the filtered joint accelerations), and the count of
    ticks held damped. `kinematics` may be shared with other
    systems (see LegKinematics).
    """

    def __init__(
        self,
        description: RobotDescription,
        config: ControllerConfig,
        kinematics: LegKinematics | None = None,
    ):
        super().__init__()
        kinematics = LegKinematics(description) if kinematics is None else kinematics
        self._tick = _core.LegController(
            kinematics.core, leg_control_config(description, config), description.foot_radius, config.mpc.horizon
        )
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._gait_timing = self.DeclareVectorInputPort("gait_timing", GaitTimingVector.size())
        self._plan = self.DeclareVectorInputPort("plan", MpcPlanVector.size(config.mpc.horizon))
        self._measured_torques = self.DeclareVectorInputPort("measured_torques", NUM_JOINTS)
        self._torques = self.declare_discrete_state("joint_torques", NUM_JOINTS, "torque")
        legs = LegStateVector(initial_leg_state())
        self._leg_state = self.declare_discrete_state("leg_state", legs, "decision", LEG_STATE_HELD)
        self._swing_targets = self.declare_discrete_state("swing_targets", 3 * NUM_LEGS, "world_points")
        self._foot_forces = self.declare_discrete_state("foot_forces", 3 * NUM_LEGS, "record")
        # last contact -1: "not yet seen", so the first tick latches the feet
        memory = TickMemoryVector()
        memory.set_last_contact(-1.0)
        self._memory = self.declare_discrete_state("tick_memory", memory, "decision", TICK_MEMORY_HELD)
        self._non_finite = self.declare_discrete_state("non_finite_ticks", 1, "record")  # ticks held damped
        self._fault_damping = config.fault_damping
        self.DeclarePeriodicDiscreteUpdateEvent(config.leg_control_period, 0.0, self._update)
        self.DeclareStateOutputPort("joint_torques", self._torques)
        self.DeclareStateOutputPort("leg_state", self._leg_state)
        self.DeclareStateOutputPort("swing_targets", self._swing_targets)
        self.DeclareStateOutputPort("foot_forces", self._foot_forces)

    def non_finite_ticks(self, context) -> int:
        """How many ticks found the robot state or the plan not finite (and
        held the joints damped instead), in the root `context`."""
        return int(self.GetMyContextFromRoot(context).get_discrete_state(self._non_finite).GetAtIndex(0))

    def _update(self, context, discrete_state):
        robot_state = self._robot_state.Eval(context)
        # the core checks that the state, the plan and the law's torques are
        # finite (a numpy check costs more than the law inside the loop); a
        # finite state can lie beyond the law's arithmetic (joint speeds of
        # 1e160 rad/s, as a stride map's chord step proposed: torques NaN)
        finite = self._tick.update(
            context.get_time(),
            robot_state,
            self._gait_timing.Eval(context),
            self._plan.Eval(context),
            self._measured_torques.Eval(context),
            discrete_state.get_mutable_value(self._torques),
            discrete_state.get_mutable_value(self._leg_state),
            discrete_state.get_mutable_value(self._swing_targets),
            discrete_state.get_mutable_value(self._foot_forces),
            discrete_state.get_mutable_value(self._memory),
        )
        if not finite:
            torques = discrete_state.get_mutable_value(self._torques)
            # a non-finite estimate, plan or law's torque never reaches the
            # motors: damp the joints on the speeds that are known, and count
            # the tick
            speeds = np.nan_to_num(robot_state[JOINT_VELOCITIES], nan=0.0, posinf=0.0, neginf=0.0)
            torques[:] = np.nan_to_num(-self._fault_damping * speeds, posinf=0.0, neginf=0.0)
            discrete_state.get_mutable_value(self._non_finite)[0] += 1
