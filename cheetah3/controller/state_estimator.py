"""StateEstimator: the robot state from what a real robot senses (Sec. I):
the IMU, the joint encoders and the contact schedule.

Orientation and angular velocity come from the IMU (as in the MIT code, which
uses the IMU's own attitude). Body position and velocity come from the
linear Kalman filter of core/include/cheetah3/position_velocity_filter.hpp, fed
with the IMU acceleration and the stance legs' kinematics; the filter's
state and covariance live in the system's discrete state, and the tick is
computed by the compiled core (cheetah3._core.StateEstimator). A sample with a
non-finite value is rejected: the estimate is held and the rejection counted
in the state (and in `rejected_samples`, for metrics).

Input ports:
  imu (ImuSampleVector): see cheetah3.world.simulated_sensors.
  joint_encoders (JointEncoderVector): joint positions then velocities.
  leg_state (LegStateVector): from LegController (the detected contacts
    and the schedule's phases, for the filter's trust in each leg).
Output ports:
  robot_state (RobotStateVector): the same layout as the ground truth; the
    estimate of the last update (the robot at rest at the origin before the
    first).
State: the published estimate (`estimate`, a RobotStateVector; the output
port is this group), and beside it the filter's (EstimatorStateVector: its
state, covariance, flags and the rejections counted).
The legs' kinematics (`kinematics`) may be the controller's own
(diagrams.controller's LocomotionController.kinematics), shared.
"""

from pydrake.systems.framework import LeafSystem

from cheetah3 import _core
from cheetah3.core_structs import core_struct
from cheetah3.estimation.estimation_config import FilterNoise
from cheetah3.robot.leg_kinematics import LegKinematics
from cheetah3.robot.robot_description import GRAVITY, RobotDescription
from cheetah3.signals import (
    EstimatorStateVector,
    ImuSampleVector,
    JointEncoderVector,
    LegStateVector,
    RobotStateVector,
)
from cheetah3.state_groups import DeclaresState
from cheetah3.witness_functions import WithoutWitnessFunctions

# what the filter's memory holds (cheetah3.state_groups): the filter's state;
# the covariance follows the contact schedule alone, and the flags and counts
# are decisions
ESTIMATOR_STATE_HELD = {"filter": "filter"}


class StateEstimator(DeclaresState, WithoutWitnessFunctions, LeafSystem):
    def __init__(
        self,
        description: RobotDescription,
        period: float,
        noise: FilterNoise | None = None,
        kinematics: LegKinematics | None = None,
    ):
        super().__init__()
        kinematics = LegKinematics(description) if kinematics is None else kinematics
        self._estimator = _core.StateEstimator(
            kinematics.core,
            description.foot_radius,
            period,
            core_struct(noise or FilterNoise()),
            GRAVITY,
        )
        self._imu = self.DeclareVectorInputPort("imu", ImuSampleVector.size())
        self._encoders = self.DeclareVectorInputPort("joint_encoders", JointEncoderVector.size())
        self._leg_state = self.DeclareVectorInputPort("leg_state", LegStateVector.size())
        self._state = self.declare_discrete_state(
            "estimator_state", EstimatorStateVector(), "decision", ESTIMATOR_STATE_HELD
        )
        at_rest = RobotStateVector()
        at_rest.quaternion()[0] = 1.0  # the identity
        self._estimate_index = self.declare_discrete_state("estimate", at_rest.value(), "robot_state")
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        # An unrestricted initialisation runs before the other systems'
        # (discrete) ones, which then read the first estimate: the MPC's
        # first plan, at Initialize(), is made on it.
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclareStateOutputPort("robot_state", self._estimate_index)

    def rejected_samples(self, context) -> int:
        """How many sensor samples were rejected as non-finite."""
        state = EstimatorStateVector(self.GetMyContextFromRoot(context).get_discrete_state(self._state).get_value())
        return int(state.rejected())

    def _initialize(self, context, state):
        discrete = state.get_mutable_discrete_state()
        self._tick(context, discrete)

    def _update(self, context, discrete_state):
        self._tick(context, discrete_state)

    def _tick(self, context, discrete_state) -> None:
        self._estimator.update(
            discrete_state.get_mutable_value(self._state),
            discrete_state.get_mutable_value(self._estimate_index),
            self._imu.Eval(context),
            self._encoders.Eval(context),
            self._leg_state.Eval(context),
        )
