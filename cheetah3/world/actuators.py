"""Actuators: the torque-speed limits of the leg motors between the
controller and the plant, as a diagram of Drake's own C++ systems (no Python
runs in it per tick).

The model of cheetah3.robot.actuator_model, joint by joint, in two linear
stages and two saturations (ActuatorConfig.linear_stages): for an electric
joint the drive voltage v = clip(R / (1.5 K_t N) tau + 2 K_t N qdot, +-V),
then the delivered torque clip(1.5 K_t N / R (v - 2 K_t N qdot),
+-N tau_m,max); for a hydraulic one the same in torque units. Each stage is
a MatrixGain on [input; robot state].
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
        # [u; x] -> rows of the two stages, u the stage's input, x the robot state
        if config.enabled:
            drive, back_emf_gain, drive_limit, torque_gain, limit = config.linear_stages()
            back_emf = np.zeros((NUM_JOINTS, ROBOT_STATE_SIZE))
            back_emf[:, JOINT_VELOCITIES] = np.diag(back_emf_gain)
            stages = [
                (np.hstack([np.diag(drive), back_emf]), -drive_limit, drive_limit),
                (torque_gain[:, None] * np.hstack([np.eye(NUM_JOINTS), -back_emf]), -limit, limit),
            ]
        else:
            stages = [(np.hstack([np.eye(NUM_JOINTS), np.zeros((NUM_JOINTS, ROBOT_STATE_SIZE))]), None, None)]
        source = None
        for index, (matrix, low, high) in enumerate(stages):
            stacked = builder.AddNamedSystem(f"stage{index}_inputs", Multiplexer([NUM_JOINTS, ROBOT_STATE_SIZE]))
            if source is None:
                builder.ExportInput(stacked.get_input_port(0), "commanded_torques")
                builder.ExportInput(stacked.get_input_port(1), "robot_state")
            else:
                builder.Connect(source, stacked.get_input_port(0))
                builder.ConnectInput("robot_state", stacked.get_input_port(1))
            gain = builder.AddNamedSystem(f"stage{index}", MatrixGain(matrix))
            builder.Connect(stacked.get_output_port(), gain.get_input_port())
            source = gain.get_output_port()
            if low is not None:
                clip = builder.AddNamedSystem(f"stage{index}_limits", Saturation(low, high))
                builder.Connect(source, clip.get_input_port())
                source = clip.get_output_port()
        builder.ExportOutput(source, "joint_torques")
        builder.BuildInto(self)
