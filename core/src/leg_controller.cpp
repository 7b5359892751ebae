#include "cheetah3/leg_controller.hpp"

#include <cmath>

namespace cheetah3 {

LegRows PlannedForcesAt(const double* plan, const MpcPlanLayout& layout, double t) {
  const double elapsed = t - plan[layout.time().start];
  const double steps = elapsed / plan[layout.step().start] + 1e-6;
  const int last = layout.horizon - 1;
  // before the first plan elapsed is inf
  const int step = steps < last ? std::max(static_cast<int>(std::floor(steps)), 0) : last;
  return Eigen::Map<const LegRows>(plan + layout.forces().start + 12 * step);
}

LegController::LegController(std::shared_ptr<LegKinematics> kinematics, const LegControlConfig& control,
                             double foot_radius, int horizon)
    : kinematics_(kinematics),
      detector_(kinematics, control.contact_detection, foot_radius, control.period, control.gravity),
      law_(kinematics, control),
      layout_{horizon} {}

JointVector LegController::Update(double t, const RobotStateVector& robot_state, const GaitTimingVector& gait,
                                  const double* plan, const JointVector& measured_torques, TickMemoryVector& memory,
                                  LegStateVector& legs, LegRows& swing_targets, LegRows& planned_forces) const {
  using namespace gait_timing;
  const GaitTiming timing{gait[kPeriod.start], gait.segment<4>(kOffsets.start), gait.segment<4>(kDutyFactors.start)};
  const GaitLegState scheduled = GaitLegStateAt(timing, t - gait[kCycleStart.start]);
  const Vector4 stance_duration = timing.duty_factors * timing.period;
  const Vector4 swing_duration = (Vector4::Ones() - timing.duty_factors) * timing.period;

  ContactDetectorState detection =
      UnpackDetectorState(memory.segment<detector_state::kSize>(tick_memory::kDetector.start));
  detector_.Update(robot_state, scheduled.contact, scheduled.phase, stance_duration, measured_torques, detection);
  memory.segment<detector_state::kSize>(tick_memory::kDetector.start) = PackDetectorState(detection);

  planned_forces = PlannedForcesAt(plan, layout_, t);
  const LegRows footholds = Eigen::Map<const LegRows>(plan + layout_.footholds().start);
  LegControlMemory law_memory;
  law_memory.liftoff = Eigen::Map<const LegRows>(memory.data() + tick_memory::kLiftoff.start);
  law_memory.last_contact = memory.segment<4>(tick_memory::kLastContact.start);
  law_memory.swing_targets = swing_targets;
  const LegSchedule schedule{scheduled.contact, scheduled.phase,          stance_duration,
                             swing_duration,    gait[kSwingHeight.start], gait[kHorizontalFraction.start]};
  const JointVector torques =
      law_.Update(robot_state, schedule, planned_forces, footholds, detection.contact, law_memory);
  Eigen::Map<LegRows>(memory.data() + tick_memory::kLiftoff.start) = law_memory.liftoff;
  memory.segment<4>(tick_memory::kLastContact.start) = law_memory.last_contact;
  swing_targets = law_memory.swing_targets;
  legs.segment<4>(leg_state::kContact.start) = detection.contact;
  legs.segment<4>(leg_state::kPhase.start) = scheduled.phase;
  legs.segment<4>(leg_state::kScheduled.start) = scheduled.contact;
  legs.segment<4>(leg_state::kSurprise.start) = detection.contact - scheduled.contact;
  legs.segment<4>(leg_state::kProbability.start) = detection.probability;
  legs.segment<3>(leg_state::kGroundPlane.start) = detection.plane;
  return torques;
}

}  // namespace cheetah3
