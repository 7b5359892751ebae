"""The hardware-in-the-loop rig: emulated motor controllers on python-can
buses, backed by a simulated robot: a MultibodyPlant (physics "drake") or
MuJoCo (physics "mujoco", diagrams.mujoco_plant).

The host side (CanLegHardware) sends its frames, then calls `step(now)`:
each emulated motor answers its frame with the state before it (as the
firmware does), then the plant advances one control period under the
motors' own law tau = kp (p_des - p) + kd (v_des - v) + tau_ff, recomputed at
every plant step. The rig also serves the IMU samples the host reads, and
the ground truth for the run's metrics.
"""

import dataclasses

import numpy as np
from pydrake.geometry import MeshcatVisualizer
from pydrake.systems.analysis import InitializeParams, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain

from cheetah3.diagrams.live_view import EstimatedRobotView
from cheetah3.diagrams.mujoco_station import make_mujoco_plant
from cheetah3.diagrams.scenario import DEFAULT_CONTACT_APPROXIMATION
from cheetah3.diagrams.simulated_robot import add_robot_on_terrain, permutation_matrix, place_debris, place_robot
from cheetah3.diagrams.terrain import Terrain
from cheetah3.hardware.motor_emulator import EmulatedMotor, MotorBoardEmulator
from cheetah3.hardware.motor_layout import MotorLayout
from cheetah3.robot.robot_description import GRAVITY, NUM_JOINTS, RobotDescription
from cheetah3.robot.robot_state import ANGULAR_VELOCITY, LINEAR_VELOCITY, QUATERNION, rotation_from_quaternion


@dataclasses.dataclass(frozen=True)
class RigSnapshot:
    """The emulated robot's own state at one instant (EmulatedRobot.snapshot):
    its plant's context, its motors (copies) and the velocity its IMU
    differentiates from. None of it is in the host diagram's context."""

    plant_context: object
    motors: dict
    previous_velocity: np.ndarray
    frames_at_advance: dict


class EmulatedRobot:
    """See the module docstring. `device_buses`: channel -> python-can bus
    (the motors' end of each bus)."""

    def __init__(
        self,
        description: RobotDescription,
        layout: MotorLayout,
        device_buses: dict,
        control_period: float,
        plant_time_step: float = 0.001,
        terrain: Terrain | None = None,
        body_height: float | None = None,
        contact_approximation: str = DEFAULT_CONTACT_APPROXIMATION,
        joint_positions: np.ndarray | None = None,
        meshcat=None,
        physics: str = "drake",
    ):
        """The robot starts at rest with its body origin `body_height` above
        the ground (None: the robot's standing height), standing, or with its joints at `joint_positions`
        (canonical order; e.g. lying, operator_modes.lying_posture).
        `meshcat`: draw the emulated robot there as it moves. `physics`:
        the engine (diagrams.scenario PHYSICS_ENGINES)."""
        steps = control_period / plant_time_step
        if abs(steps - round(steps)) > 1e-6:
            raise ValueError(f"control period {control_period} s is not a multiple of the plant step {plant_time_step}")
        self.layout = layout
        self.description = description
        self.physics = physics
        self._steps_per_tick = int(round(steps))
        self._dt = plant_time_step
        builder = DiagramBuilder()
        body_height = description.nominal_body_height if body_height is None else body_height
        if joint_positions is None:
            joint_positions = description.standing_joint_positions(body_height)
        if physics == "mujoco":
            plant = builder.AddNamedSystem(
                "plant",
                make_mujoco_plant(description, plant_time_step, terrain or Terrain(), body_height, joint_positions),
            )
            truth, torques = plant.GetOutputPort("robot_state"), plant.GetInputPort("joint_torques")
            if meshcat is not None:
                EstimatedRobotView(builder, description, truth, meshcat)
        else:
            robot = add_robot_on_terrain(
                builder, description, plant_time_step, terrain, contact_approximation=contact_approximation
            )
            to_actuation = builder.AddNamedSystem(
                "joint_torques_to_actuation", MatrixGain(permutation_matrix(robot.actuation_rows, NUM_JOINTS).T)
            )
            builder.Connect(to_actuation.get_output_port(), robot.plant.get_actuation_input_port(robot.model))
            truth, torques = robot.ground_truth.get_output_port(), to_actuation.get_input_port()
            if meshcat is not None:
                MeshcatVisualizer.AddToBuilder(builder, robot.scene_graph, meshcat)
        self._diagram = builder.Build()
        self._simulator = Simulator(self._diagram)
        self._context = self._simulator.get_mutable_context()
        if physics != "mujoco":  # MuJoCo's default state is already this pose
            place_robot(robot.plant, robot.body, robot.drake_positions, self._context, body_height, joint_positions)
            place_debris(robot.plant, robot.debris, robot.terrain, self._context)
        self._truth_port, self._torque_port = truth, torques
        self._truth_context = truth.get_system().GetMyContextFromRoot(self._context)
        self._torque_context = torques.get_system().GetMyMutableContextFromRoot(self._context)
        self._motors = {m.joint: EmulatedMotor(m.can_id, m.ranges) for m in layout.motors}
        self.boards = [
            MotorBoardEmulator(device_buses[channel], [self._motors[m.joint] for m in layout.on_channel(channel)])
            for channel in layout.channels
        ]
        self._no_joint_motion = np.zeros(12)
        self._previous_velocity = np.zeros(3)
        self._simulator.Initialize()
        self._sync_motors()
        self._frames_at_advance = {joint: 0 for joint in self._motors}

    def robot_state(self) -> np.ndarray:
        """Ground truth (37, canonical layout)."""
        return self._truth_port.Eval(self._truth_context)

    def imu_sample(self) -> np.ndarray:
        """(10) quaternion, body angular velocity, body specific force."""
        x = self.robot_state()
        rotation = rotation_from_quaternion(x[QUATERNION])
        acceleration = (x[LINEAR_VELOCITY] - self._previous_velocity) / (self._dt * self._steps_per_tick)
        return np.concatenate(
            [x[QUATERNION], rotation.T @ x[ANGULAR_VELOCITY], rotation.T @ (acceleration + [0.0, 0.0, GRAVITY])]
        )

    @property
    def time(self) -> float:
        return self._context.get_time()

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

    def every_motor_commanded(self) -> bool:
        """Whether every motor has had a frame since the last `advance`."""
        return all(motor.frames > self._frames_at_advance[joint] for joint, motor in self._motors.items())

    def any_motor_commanded(self) -> bool:
        return any(motor.frames > self._frames_at_advance[joint] for joint, motor in self._motors.items())

    def advance(self) -> None:
        """Advances the plant by one control period under the motors' torques
        (recomputed at every plant step)."""
        self._previous_velocity = self.robot_state()[LINEAR_VELOCITY].copy()
        for _ in range(self._steps_per_tick):
            self._sync_motors()
            motor_torques = np.array([self._motors[j].torque(self._context.get_time()) for j in range(12)])
            _, _, torques = self.layout.to_joint(self._no_joint_motion, self._no_joint_motion, motor_torques)
            self._torque_port.FixValue(self._torque_context, torques)
            self._simulator.AdvanceTo(self._context.get_time() + self._dt)
        self._sync_motors()
        self._frames_at_advance = {joint: motor.frames for joint, motor in self._motors.items()}

    def snapshot(self) -> RigSnapshot:
        """The rig's state now, between two steps, for `restore` (with a
        clone of the host's context: a run taken up again from a past
        instant)."""
        motors = {joint: dataclasses.replace(motor) for joint, motor in self._motors.items()}
        return RigSnapshot(self._context.Clone(), motors, self._previous_velocity.copy(), dict(self._frames_at_advance))

    def restore(self, snapshot: RigSnapshot) -> None:
        """Puts the rig back to `snapshot` (either engine: the plant is a
        function of its context)."""
        self._context.SetTimeStateAndParametersFrom(snapshot.plant_context)
        self._simulator.Initialize(InitializeParams(suppress_initialization_events=True))
        for joint, motor in self._motors.items():  # in place: the boards hold the same motors
            saved = snapshot.motors[joint]
            for field in dataclasses.fields(motor):
                setattr(motor, field.name, getattr(saved, field.name))
        self._previous_velocity = snapshot.previous_velocity.copy()
        self._frames_at_advance = dict(snapshot.frames_at_advance)

    def step(self, now: float) -> None:
        """Answers the frames waiting on the buses, then advances the plant
        by one control period (lock step, in the host's process).

        The motors' own clock (their 25 ms watchdog) is the emulated time,
        not the host's `now`: in lock step the host never stops sending, and
        a host stall on a loaded machine must not make the emulation differ
        from run to run."""
        self.answer_frames()
        self.advance()
