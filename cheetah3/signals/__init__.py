"""The controller's vector signals, each defined once by name
(cheetah3.signals.layouts) with Python accessors (named_vector) and the
compiled core's C++ constants (generated from the same definitions)."""

from cheetah3.signals.named_vector import CLASSES, NamedVector

SrbStateVector = CLASSES["SrbStateVector"]
FilterStateVector = CLASSES["FilterStateVector"]
RobotStateVector = CLASSES["RobotStateVector"]
ImuSampleVector = CLASSES["ImuSampleVector"]
JointEncoderVector = CLASSES["JointEncoderVector"]
OperatorCommandVector = CLASSES["OperatorCommandVector"]
LegStateVector = CLASSES["LegStateVector"]
GaitTimingVector = CLASSES["GaitTimingVector"]
MpcPlanVector = CLASSES["MpcPlanVector"]
MpcSolveRecordVector = CLASSES["MpcSolveRecordVector"]
MpcCadenceVector = CLASSES["MpcCadenceVector"]
MpcRequestVector = CLASSES["MpcRequestVector"]
MpcSnapshotVector = CLASSES["MpcSnapshotVector"]
PlannerLinkVector = CLASSES["PlannerLinkVector"]
DetectorStateVector = CLASSES["DetectorStateVector"]
TickMemoryVector = CLASSES["TickMemoryVector"]
EstimatorStateVector = CLASSES["EstimatorStateVector"]
MotorExchangeVector = CLASSES["MotorExchangeVector"]
CanCounterVector = CLASSES["CanCounterVector"]
MotorReplyVector = CLASSES["MotorReplyVector"]

__all__ = ["NamedVector", *CLASSES]
