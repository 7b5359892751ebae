"""The robot side of a run, simulated or real, behind one interface.

In the manner of manipulation's `MakeHardwareStation(scenario, hardware)` and
Drake's `hardware_sim`: implementations of one Station, the simulated
robot (diagrams.simulated_station: the scenario's simulated world,
diagrams.simulated_world, on its physics engine: the robot on its terrain,
the sensors, the actuators, the scenario's kicks) and the real one
(diagrams.hardware_station: the leg motors over CAN behind the safety
supervisor, and the IMU), each one Diagram with the same ports and the same
methods for the run loop (diagrams.runner), which picks one
(`make_station`) and never asks again which one it has.

Input ports (both):
  joint_torques (12): the controller's joint torques (N m, canonical order).
Output ports (both):
  imu (ImuSampleVector), joint_encoders (JointEncoderVector): the sensors
    (cheetah3.world.simulated_sensors; absent from a ground-truth
    simulation, which has none).
  measured_torques (12): the torques the joints deliver (N m).
Each station adds its own (see its module).
"""

from __future__ import annotations

import abc
import dataclasses

import numpy as np
from pydrake.systems.framework import Diagram

from cheetah3.diagrams.scenario import Scenario
from cheetah3.robot.robot_description import RobotDescription


@dataclasses.dataclass
class StationRecord:
    """What a station recorded of a run besides the controller's signals:
    the contact forces of the ground on each foot and their points (n, 4,
    3, world frame; at `contact_times`; none on hardware), and on hardware
    what its metrics report (`hardware`: the supervisor's state and fault,
    the CAN counters)."""

    contact_times: np.ndarray
    contact_forces: np.ndarray
    contact_points: np.ndarray
    hardware: dict = dataclasses.field(default_factory=dict)


def no_contacts() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.zeros(0), np.zeros((0, 4, 3)), np.zeros((0, 4, 3))


class Station(abc.ABC):
    """The robot side of a run: `diagram` (the ports of the module
    docstring), and what the run loop asks of it. Every method that takes a
    `root_context` reads or writes the station's part of the run's context."""

    paced: bool = False  # whether its ticks run on the wall clock (a robot's)

    def __init__(self, diagram: Diagram):
        self.diagram = diagram

    @abc.abstractmethod
    def feeds_ground_truth(self, scenario: Scenario) -> bool:
        """Whether the controller runs on the station's ground truth (a
        simulation's `state_source: ground_truth`) rather than the
        estimator on its sensors."""

    @abc.abstractmethod
    def truth_port(self, station_system, estimate_port):
        """The robot state the run records and checks for a fall: the ground
        truth where there is one, else `estimate_port` (the estimator's)."""

    @abc.abstractmethod
    def connect_supervision(self, builder, station_system, control_system) -> None:
        """Connects what a robot's operator modes and safety supervisor
        exchange with the controller: the operator's mode requests, the
        station's operator mode, and the controller's faults (its planner's);
        a simulation has none (it walks throughout)."""

    def logged_signals(self, station_system) -> dict:
        """The station's output ports (of `station_system`, by name) that
        the run's one logger samples with the controller's signals
        (diagrams.signal_log), at the log period; none by default."""
        return {}

    @abc.abstractmethod
    def add_loggers(self, builder, station_system, period: float, log) -> None:
        """Adds the station's own loggers (every `period` s), and takes its
        logged_signals from `log`, the run's SignalLog."""

    @abc.abstractmethod
    def add_live_view(self, builder, station_system, description: RobotDescription, meshcat, estimate_port) -> None:
        """Draws the robot in `meshcat` as it runs."""

    def may_fall(self, root_context) -> bool:
        """Whether a fall counts now (a robot lying, or standing up, has not
        fallen)."""
        return True

    def has_stopped(self, root_context) -> bool:
        """Whether the robot has stopped (its supervisor), ending the run."""
        return False

    @abc.abstractmethod
    def finish(self, simulator, clock, interrupted: bool) -> None:
        """The end of a run (`interrupted`: by Ctrl-C), before `record`: on a
        robot, the supervisor's damped stop."""

    def status(self, root_context) -> dict:
        """What the station reports of itself as it runs (a robot's
        supervisor and buses); nothing in simulation."""
        return {}

    @abc.abstractmethod
    def record(self, root_context) -> StationRecord:
        """What the station recorded of the run."""

    @abc.abstractmethod
    def close(self) -> None:
        """Releases what the station holds open (a robot's buses)."""


__all__ = ["Station", "StationRecord", "no_contacts"]
