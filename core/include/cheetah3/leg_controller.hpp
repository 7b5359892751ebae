// The leg controller's 1 kHz tick: the schedule of the active gait at this
// instant, contact detection on it (which feet are down, the ground plane),
// then per leg swing (eq. 1-3) or stance (eq. 4) control with the current
// step of the MPC's force plan and its footholds.
#pragma once

#include <memory>

#include "cheetah3/contact_detection.hpp"
#include "cheetah3/gait_schedule.hpp"
#include "cheetah3/leg_control.hpp"

namespace cheetah3 {

// The tick publishes a LegStateVector, reads the MPC's MpcPlanVector (its
// layout MpcPlanLayout) and keeps a TickMemoryVector
// (cheetah3/signal_layouts.hpp).
static_assert(tick_memory::kDetector.size == detector_state::kSize);

// The forces of the plan's step that time t falls in: step j covers
// [time + j step, time + (j + 1) step); the last step's past the horizon,
// and before the first plan (time -inf) the first step's.
LegRows PlannedForcesAt(const double* plan, const MpcPlanLayout& layout, double t);

class LegController {
 public:
  // Contact detection by control.contact_detection.
  LegController(std::shared_ptr<LegKinematics> kinematics, const LegControlConfig& control, double foot_radius,
                int horizon);

  // One tick at time t from the robot state, the gait's timing, the MPC's
  // plan and the torques the motors deliver; returns the joint torques and
  // writes the legs' state, the swing targets and the plan's forces of the
  // current step, updating `memory`.
  JointVector Update(double t, const RobotStateVector& robot_state, const GaitTimingVector& gait, const double* plan,
                     const JointVector& measured_torques, TickMemoryVector& memory, LegStateVector& legs,
                     LegRows& swing_targets, LegRows& planned_forces) const;

  int plan_size() const { return layout_.size(); }

 private:
  std::shared_ptr<LegKinematics> kinematics_;
  ContactDetector detector_;
  LegControlLaw law_;
  MpcPlanLayout layout_;
};

}  // namespace cheetah3
