"""Actuators: the torque-speed limits of the leg motors between the
controller and the plant (or the hardware model)."""

from pydrake.systems.framework import LeafSystem

from cheetah3.robot.actuator_model import ActuatorConfig, core_model
from cheetah3.robot.robot_state import JOINT_VELOCITIES, ROBOT_STATE_SIZE


class Actuators(LeafSystem):
    """Input ports:
      commanded_torques (12): from the controller (N m, canonical order).
      robot_state (37): for the joint speeds.
    Output ports:
      joint_torques (12): what the motors deliver (N m), direct feedthrough.
    """

    def __init__(self, config: ActuatorConfig):
        super().__init__()
        self._config = config
        self._model = core_model(config)
        self._commanded = self.DeclareVectorInputPort("commanded_torques", 12)
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self.DeclareVectorOutputPort(
            "joint_torques",
            12,
            self._calc_torques,
            prerequisites_of_calc={self._commanded.ticket(), self._robot_state.ticket()},
        )

    def _calc_torques(self, context, output):
        commanded = self._commanded.Eval(context)
        if not self._config.enabled:
            output.SetFromVector(commanded)
            return
        speeds = self._robot_state.Eval(context)[JOINT_VELOCITIES]
        output.SetFromVector(self._model.delivered_torques(commanded, speeds))
