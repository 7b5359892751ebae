"""The leg actuators' torque-speed limits: a permanent-magnet motor behind a
gearbox, fed from a battery through a current-controlled drive.

For a joint torque command tau at joint speed qdot, with gear ratio N, motor
torque constant K_t, winding resistance R, supply voltage V and motor torque
limit tau_m,max (the MIT ActuatorModel's physics, Cheetah 3 constants):

  current for the command   i   = tau / (N * 1.5 K_t)
  back-EMF                  e   = 2 K_t N qdot
  drive voltage             v   = clip(i R + e, -V, V)
  delivered joint torque    tau_out = N * clip(1.5 K_t (v - e) / R, +-tau_m,max)

so full torque holds up to the knee speed and falls linearly to zero at the
no-load speed V / (2 K_t N): 15.9 rad/s at the Cheetah 3's hips and 13.8 rad/s
at its knees at 65 V. Twice the voltage doubles those speeds ("30 rad/s legs").

The model is computed by the compiled core (cheetah3._core.ActuatorModel).
"""

import dataclasses

import numpy as np

from cheetah3 import _core


@dataclasses.dataclass
class ActuatorConfig:
    """Motor constants per joint (abad, hip, knee), repeated for every leg.

    gear_ratios: N. motor_torque_limit: tau_m,max (N m at the motor).
    torque_constant: K_t (N m / A). resistance: R (ohm). voltage: V (V).
    enabled: false passes torques through unchanged (only the plant's effort
    limits then apply).
    """

    gear_ratios: list[float] = dataclasses.field(default_factory=lambda: [7.66666666667, 7.66666666667, 8.846])
    motor_torque_limit: float = 27.2
    torque_constant: float = 0.266
    resistance: float = 0.45
    voltage: float = 65.0
    enabled: bool = True

    def joint_gear_ratios(self) -> np.ndarray:
        """(12,) gear ratio of every joint, canonical order."""
        return np.array(list(self.gear_ratios) * 4, dtype=float)

    def no_load_speeds(self) -> np.ndarray:
        """(3,) joint speeds (rad/s) at which no torque is left: V / (2 K_t N)."""
        return self.voltage / (2.0 * self.torque_constant * np.asarray(self.gear_ratios, dtype=float))

    def knee_speeds(self) -> np.ndarray:
        """(3,) highest joint speeds (rad/s) at which the full torque is available."""
        full_torque_current = self.motor_torque_limit / (1.5 * self.torque_constant)
        return (self.voltage - full_torque_current * self.resistance) / (
            2.0 * self.torque_constant * np.asarray(self.gear_ratios, dtype=float)
        )


def core_model(config: ActuatorConfig) -> _core.ActuatorModel:
    """The compiled model of `config` (cheetah3._core.ActuatorModel)."""
    return _core.ActuatorModel(
        np.asarray(config.gear_ratios, dtype=float),
        config.motor_torque_limit,
        config.torque_constant,
        config.resistance,
        config.voltage,
        config.enabled,
    )


def delivered_torques(config: ActuatorConfig, commanded: np.ndarray, joint_velocities: np.ndarray) -> np.ndarray:
    """(12,) joint torques the actuators deliver for the commanded ones at
    the given joint speeds (see the module docstring)."""
    return core_model(config).delivered_torques(np.asarray(commanded, dtype=float), np.asarray(joint_velocities))


def torque_limits(
    config: ActuatorConfig, joint_velocities: np.ndarray, effort_limits: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper), each (12,): the most negative and most positive joint
    torques the actuators can deliver at these joint speeds (N m), also
    within the joints' effort limits."""
    return core_model(config).torque_limits(
        np.asarray(joint_velocities, dtype=float), np.asarray(effort_limits, dtype=float)
    )
