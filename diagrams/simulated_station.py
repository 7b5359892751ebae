"""The simulated station: the scenario's simulated world
(diagrams.simulated_world: the robot on its terrain on the scenario's
physics engine, the actuators, the kicks and the sensors) behind the
station's ports (diagrams.station).

Ports beyond the station's own (the world's):
  ground_truth (RobotStateVector): the plant's state, canonical layout.
  foot_contacts (24): the ground's force on each foot and its contact point,
    which the run records (in the run's one logger, with the controller's
    signals: one logger fewer for the simulator to visit every tick).
  and the engine's for its live view (Drake's query_object).

A station for a ground-truth run (scenario.state_source "ground_truth") has
no sensors, and so no imu and joint_encoders ports: nothing would read
them, and their noise and sample-and-hold would still cost every tick.
"""

from __future__ import annotations

from cheetah3.diagrams.contact_logger import split_foot_contacts
from cheetah3.diagrams.scenario import Scenario
from cheetah3.diagrams.simulated_world import SimulatedWorld
from cheetah3.diagrams.station import Station, StationRecord
from cheetah3.robot.robot_description import RobotDescription


class SimulatedStation(Station):
    """See the module docstring; on any physics engine. It has the ground
    truth (fed to the controller when the scenario's state_source asks for
    it), no supervisor (it walks throughout), nothing to finish or close,
    and it records the foot contacts. `world`: the SimulatedWorld (the
    station's diagram)."""

    def __init__(self, scenario: Scenario, description: RobotDescription):
        world = SimulatedWorld(scenario, description, sensors=scenario.state_source == "estimator")
        world.set_name("simulated_station")
        super().__init__(world)
        self.world: SimulatedWorld = world
        self._contacts = None

    def feeds_ground_truth(self, scenario: Scenario) -> bool:
        return scenario.state_source == "ground_truth"

    def truth_port(self, station_system, estimate_port):
        return station_system.GetOutputPort("ground_truth")

    def connect_supervision(self, builder, station_system, control_system) -> None:
        """Nothing: a simulation walks throughout (the MPC's operator_mode
        left unconnected), and no supervisor stops it."""

    def logged_signals(self, station_system) -> dict:
        return {"foot_contacts": station_system.GetOutputPort("foot_contacts")}

    def add_loggers(self, builder, station_system, period: float, log) -> None:
        self._contacts = log.signal("foot_contacts")

    def add_live_view(self, builder, station_system, description, meshcat, estimate_port) -> None:
        self.world.add_live_view(builder, station_system, description, meshcat)

    def finish(self, simulator, clock, interrupted: bool) -> None:
        """Nothing: a simulation just ends."""

    def close(self) -> None:
        """Nothing: a simulation holds nothing open."""

    def record(self, root_context) -> StationRecord:
        log = self._contacts.FindLog(root_context)
        forces, points = split_foot_contacts(log.data().T)
        return StationRecord(log.sample_times().copy(), forces, points)


__all__ = ["SimulatedStation"]
