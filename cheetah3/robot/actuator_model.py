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
"""

import dataclasses

import numpy as np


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


def delivered_torques(config: ActuatorConfig, commanded: np.ndarray, joint_velocities: np.ndarray) -> np.ndarray:
    """(12,) joint torques the actuators deliver for the commanded ones at
    the given joint speeds (see the module docstring)."""
    gear = config.joint_gear_ratios()
    kt, resistance = config.torque_constant, config.resistance
    current = commanded / (gear * 1.5 * kt)
    back_emf = 2.0 * kt * gear * joint_velocities
    voltage = np.minimum(np.maximum(current * resistance + back_emf, -config.voltage), config.voltage)
    motor_torque = 1.5 * kt * (voltage - back_emf) / resistance
    limit = config.motor_torque_limit
    return gear * np.minimum(np.maximum(motor_torque, -limit), limit)


def torque_limits(
    config: ActuatorConfig, joint_velocities: np.ndarray, effort_limits: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper), each (12,): the most negative and most positive joint
    torques the actuators can deliver at these joint speeds (N m), also
    within the joints' effort limits."""
    effort_limits = np.asarray(effort_limits, dtype=float)
    if not config.enabled:
        return -effort_limits, effort_limits
    saturating = 1e3 * effort_limits
    upper = np.minimum(delivered_torques(config, saturating, joint_velocities), effort_limits)
    lower = np.maximum(delivered_torques(config, -saturating, joint_velocities), -effort_limits)
    return lower, upper
