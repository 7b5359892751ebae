"""RerunStreamer: the run streamed live to a rerun viewer (`--rerun-connect
ADDRESS`, e.g. rerun+http://127.0.0.1:9876/proxy), drawn as run.rrd draws
it (diagrams.rerun_frames): the robot from its URDF, posed by the body's
and the joints' transforms, on the terrain's boxes; the feet and the MPC's
forces on them; the joint angles; with the recording's blueprint.

Input ports:
  robot_state (37): the ground truth in simulation, the estimate on hardware.
  foot_forces (12): the current MPC step's forces on the feet (N, world).
It logs FRAME_RATE times a second of simulated time, on the `sim_time`
timeline.
"""

from __future__ import annotations

import rerun as rr
from pydrake.systems.framework import LeafSystem

from cheetah3.diagrams.rerun_frames import (
    TIMELINE,
    blueprint,
    log_frame,
    log_pose,
    log_static_frame_styles,
    log_static_scene,
)
from cheetah3.diagrams.terrain import Terrain
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import JOINT_NAMES, NUM_LEGS, RobotDescription
from cheetah3.robot.robot_state import JOINT_POSITIONS, ROBOT_STATE_SIZE
from cheetah3.witness_functions import WithoutWitnessFunctions

FRAME_RATE = 30.0


class RerunStreamer(WithoutWitnessFunctions, LeafSystem):
    """See the module docstring; `terrain`: what the robot walks on (flat
    ground if None)."""

    def __init__(self, description: RobotDescription, address: str, terrain: Terrain | None = None):
        super().__init__()
        self._description = description
        self._kinematics = LegKinematics(description)
        self.recording = rr.RecordingStream("cheetah3")
        self.recording.connect_grpc(address, default_blueprint=blueprint())
        self._tree = log_static_scene(self.recording, description, terrain)
        log_static_frame_styles(self.recording, description)
        self._closed = False
        self._robot_state = self.DeclareVectorInputPort("robot_state", ROBOT_STATE_SIZE)
        self._foot_forces = self.DeclareVectorInputPort("foot_forces", 3 * NUM_LEGS)
        self.DeclarePeriodicPublishEvent(1.0 / FRAME_RATE, 0.0, self._log)

    def _log(self, context):
        state = self._robot_state.Eval(context)
        recording = self.recording
        recording.set_time(TIMELINE, duration=context.get_time())
        forces = self._foot_forces.Eval(context).reshape(NUM_LEGS, 3)
        log_pose(recording, self._tree, state)
        log_frame(recording, self._kinematics, self._description, state, forces)
        for name, angle in zip(JOINT_NAMES, state[JOINT_POSITIONS]):
            recording.log(f"joint_angles/{name}", rr.Scalars(float(angle)))

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Flushes what is still queued to the viewer, then disconnects
        (once; a run's diagram closes it at its end)."""
        if not self._closed:
            self.recording.flush()
            self.recording.disconnect()
            self._closed = True


def add_rerun_streamer(
    builder, description: RobotDescription, address: str, robot_state_port, control, terrain: Terrain | None = None
) -> RerunStreamer:
    """A RerunStreamer to `address`, fed by the controller sub-diagram
    `control`, drawing `terrain`."""
    streamer = builder.AddNamedSystem("rerun_streamer", RerunStreamer(description, address, terrain))
    builder.Connect(robot_state_port, streamer.GetInputPort("robot_state"))
    builder.Connect(control.GetOutputPort("foot_forces"), streamer.GetInputPort("foot_forces"))
    return streamer


__all__ = ["RerunStreamer", "add_rerun_streamer"]
