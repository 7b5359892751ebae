"""The hardware-in-the-loop rig: emulated motor controllers on python-can
buses, backed by the scenario's simulated world (diagrams.simulated_world,
on its physics engine): the same actuator model, payload, kicks, terrain and
IMU noise as `simulate`.

The host side (CanLegHardware) sends its frames, then calls `step(now)`:
each emulated motor answers its frame with the state before it (as the
firmware does), then the world advances one control period under the
motors' own law tau = kp (p_des - p) + kd (v_des - v) + tau_ff, recomputed at
every plant step, which goes through the world's actuators (their
torque-speed limits) into the plant. The rig also serves the IMU samples
the host reads (the world's simulated IMU, with the scenario's noise from
its seed), and the ground truth for the run's metrics.
"""

import dataclasses

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import InitializeParams, Simulator
from pydrake.systems.framework import DiagramBuilder

from cheetah3.diagrams.scenario import Scenario
from cheetah3.diagrams.simulated_world import RobotStart, SimulatedWorld
from cheetah3.hardware.motor_emulator import EmulatedMotor, MotorBoardEmulator
from cheetah3.hardware.motor_layout import MotorLayout
from cheetah3.robot.robot_description import RobotDescription


@dataclasses.dataclass(frozen=True)
class RigSnapshot:
    """The emulated robot's own state at one instant (EmulatedRobot.snapshot):
    its world's context (the plant, the IMU's noise and hold, the kicks'
    draws) and its motors (copies). None of it is in the host diagram's
    context."""

    world_context: object
    motors: dict  # joint -> its motor's state row (a copy)
    frames_at_advance: dict


class EmulatedRobot:
    """See the module docstring. `device_buses`: channel -> python-can bus
    (the motors' end of each bus); `world`: the SimulatedWorld."""

    def __init__(
        self,
        scenario: Scenario,
        description: RobotDescription,
        layout: MotorLayout,
        device_buses: dict,
        start: RobotStart | None = None,
        meshcat=None,
    ):
        """The world of `scenario` (its physics engine, terrain, payload,
        kicks, actuators and sensors; its random state drawn from the
        scenario's sensors.seed), the robot starting at rest at `start`
        (default: standing at the scenario's starting height; e.g. lying,
        operator_modes.lying_posture), advanced a leg-control period per
        round. `meshcat`: draw the emulated world there as it moves."""
        control_period, plant_time_step = scenario.controller.leg_control_period, scenario.plant_time_step
        steps = control_period / plant_time_step
        if abs(steps - round(steps)) > 1e-6:
            raise ValueError(f"control period {control_period} s is not a multiple of the plant step {plant_time_step}")
        self.layout = layout
        self.description = description
        self.physics = scenario.physics
        self._steps_per_tick = int(round(steps))
        self._dt = plant_time_step
        self.world = SimulatedWorld(scenario, description, sensors=True, start=start)
        builder = DiagramBuilder()
        world = builder.AddNamedSystem("world", self.world)
        if meshcat is not None:
            self.world.add_live_view(builder, world, description, meshcat)
        self._diagram = builder.Build()
        self._simulator = Simulator(self._diagram)
        self._context = self._simulator.get_mutable_context()
        self._diagram.SetRandomContext(self._context, RandomGenerator(scenario.sensors.seed))
        self._world_context = world.GetMyMutableContextFromRoot(self._context)
        self._truth_port = world.GetOutputPort("ground_truth")
        self._imu_port = world.GetOutputPort("imu")
        self._delivered_port = world.GetOutputPort("measured_torques")
        self._torque_port = world.GetInputPort("joint_torques")
        self._motors = {m.joint: EmulatedMotor(m.can_id, m.ranges) for m in layout.motors}
        self.boards = [
            MotorBoardEmulator(device_buses[channel], [self._motors[m.joint] for m in layout.on_channel(channel)])
            for channel in layout.channels
        ]
        self._no_joint_motion = np.zeros(12)
        self._torque_port.FixValue(self._world_context, np.zeros(12))  # limp until the first step
        self._simulator.Initialize()
        self._sync_motors()
        self._frames_at_advance = {joint: 0 for joint in self._motors}

    def robot_state(self) -> np.ndarray:
        """Ground truth (37, canonical layout)."""
        return self._truth_port.Eval(self._world_context)

    def delivered_torques(self) -> np.ndarray:
        """What the world's actuators deliver to the joints now (12, N m,
        canonical order): the motors' law torques through the torque-speed
        model."""
        return self._delivered_port.Eval(self._world_context)

    def imu_sample(self) -> np.ndarray:
        """(10) quaternion, body angular velocity, body specific force: the
        world's simulated IMU (ImuSampleVector), with its noise."""
        return self._imu_port.Eval(self._world_context)

    @property
    def time(self) -> float:
        return self._context.get_time()

    @property
    def context(self):
        """The rig's own context (its world's, inside the rig's diagram)."""
        return self._context

    def _sync_motors(self) -> None:
        x = self.robot_state()
        positions, velocities, _ = self.layout.to_motor(x[7:19], x[25:37], self._no_joint_motion)
        for joint, motor in self._motors.items():
            motor.position, motor.velocity = float(positions[joint]), float(velocities[joint])

    def answer_frames(self) -> int:
        """Answers the frames waiting on the buses (each motor with its state
        before the frame, on the emulated clock); returns how many."""
        now = self._context.get_time()
        return sum(board.service(now) for board in self.boards)

    def frames_since_advance(self) -> list[int]:
        """How many frames each motor has had since the last `advance` (the
        host's ticks whose frames have come: more than one when the host sent
        a tick's frames before the emulator had read the last one's)."""
        return [motor.frames - self._frames_at_advance[joint] for joint, motor in self._motors.items()]

    def every_motor_commanded(self) -> bool:
        """Whether every motor has had a frame since the last `advance`."""
        return min(self.frames_since_advance()) > 0

    def any_motor_commanded(self) -> bool:
        return max(self.frames_since_advance()) > 0

    def rounds_commanded(self) -> int:
        """The most frames a motor has had since the last `advance`."""
        return max(self.frames_since_advance())

    def advance(self, periods: int = 1) -> None:
        """Advances the world by `periods` control periods under the motors'
        torques (recomputed at every plant step, then through the world's
        actuators)."""
        for _ in range(periods * self._steps_per_tick):
            self._sync_motors()
            motor_torques = np.array([self._motors[j].torque(self._context.get_time()) for j in range(12)])
            _, _, torques = self.layout.to_joint(self._no_joint_motion, self._no_joint_motion, motor_torques)
            self._torque_port.FixValue(self._world_context, torques)
            self._simulator.AdvanceTo(self._context.get_time() + self._dt)
        self._sync_motors()
        self._frames_at_advance = {joint: motor.frames for joint, motor in self._motors.items()}

    def snapshot(self) -> RigSnapshot:
        """The rig's state now, between two steps, for `restore` (with a
        clone of the host's context: a run taken up again from a past
        instant)."""
        motors = {joint: motor.state.copy() for joint, motor in self._motors.items()}
        return RigSnapshot(self._context.Clone(), motors, dict(self._frames_at_advance))

    def restore(self, snapshot: RigSnapshot) -> None:
        """Puts the rig back to `snapshot` (on any engine: the world is a
        function of its context)."""
        self._context.SetTimeStateAndParametersFrom(snapshot.world_context)
        self._simulator.Initialize(InitializeParams(suppress_initialization_events=True))
        for joint, motor in self._motors.items():  # in place: the boards hold the same states
            motor.state[:] = snapshot.motors[joint]
        self._frames_at_advance = dict(snapshot.frames_at_advance)

    def step(self, now: float) -> None:
        """Answers the frames waiting on the buses, then advances the world
        by one control period (lock step, in the host's process).

        The motors' own clock (their 25 ms watchdog) is the emulated time,
        not the host's `now`: in lock step the host never stops sending, and
        a host stall on a loaded machine must not make the emulation differ
        from run to run."""
        self.answer_frames()
        self.advance()
