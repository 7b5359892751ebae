"""Actuators: the torque-speed limits of the leg motors between the
controller and the plant, as a diagram of Drake's own C++ systems (no Python
runs in it per tick).

The model of cheetah3.robot.actuator_model, joint by joint, in two linear
stages and two saturations (ActuatorConfig.linear_stages): for an electric
joint the drive voltage v = clip(R / (1.5 K_t N) tau + 2 K_t N qdot,
+-V), then the delivered torque clip(1.5 K_t N / R (v - 2 K_t N qdot),
+-N tau_m,max); for a hydraulic one the same in torque units. The first
stage is a MatrixGain on [input; robot state] that passes the joint speeds
on beside v (unclipped: its saturation bounds them by +-inf), the second a
MatrixGain on [v; qdot]: the same products and sums as gains on [input;
robot state] make, with fewer systems to evaluate every tick.
"""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import MatrixGain, Multiplexer, Saturation

from cheetah3.robot.actuator_model import ActuatorConfig
from cheetah3.robot.robot_description import NUM_JOINTS
from cheetah3.robot.robot_state import JOINT_VELOCITIES, ROBOT_STATE_SIZE


class Actuators(Diagram):
    """Input ports:
      commanded_torques (12): from the controller (N m, canonical order).
      robot_state (37): for the joint speeds.
    Output ports:
      joint_torques (12): what the motors deliver (N m), direct feedthrough;
        the commanded torques where the model is disabled.
    """

    def __init__(self, config: ActuatorConfig):
        super().__init__()
        builder = DiagramBuilder()
        stacked = builder.AddNamedSystem("inputs", Multiplexer([NUM_JOINTS, ROBOT_STATE_SIZE]))
        builder.ExportInput(stacked.get_input_port(0), "commanded_torques")
        builder.ExportInput(stacked.get_input_port(1), "robot_state")
        if config.enabled:
            drive, back_emf_gain, drive_limit, torque_gain, limit = config.linear_stages()
            # [u; x] -> [a u + b qdot; qdot]
            speeds = np.zeros((NUM_JOINTS, ROBOT_STATE_SIZE))
            speeds[:, JOINT_VELOCITIES] = np.eye(NUM_JOINTS)
            drive_stage = np.vstack(
                [
                    np.hstack([np.diag(drive), speeds * back_emf_gain[:, None]]),
                    np.hstack([np.zeros((NUM_JOINTS, NUM_JOINTS)), speeds]),
                ]
            )
            unbounded = np.full(NUM_JOINTS, np.inf)
            # [v; qdot] -> c (v - b qdot)
            torque_stage = torque_gain[:, None] * np.hstack([np.eye(NUM_JOINTS), -np.diag(back_emf_gain)])
            stages = [
                (drive_stage, np.r_[-drive_limit, -unbounded], np.r_[drive_limit, unbounded]),
                (torque_stage, -limit, limit),
            ]
        else:
            stages = [(np.hstack([np.eye(NUM_JOINTS), np.zeros((NUM_JOINTS, ROBOT_STATE_SIZE))]), None, None)]
        source = stacked.get_output_port()
        for index, (matrix, low, high) in enumerate(stages):
            gain = builder.AddNamedSystem(f"stage{index}", MatrixGain(matrix))
            builder.Connect(source, gain.get_input_port())
            source = gain.get_output_port()
            if low is not None:
                clip = builder.AddNamedSystem(f"stage{index}_limits", Saturation(low, high))
                builder.Connect(source, clip.get_input_port())
                source = clip.get_output_port()
        builder.ExportOutput(source, "joint_torques")
        builder.BuildInto(self)
