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

// What the tick publishes of each leg, as one vector.
namespace leg_state {
constexpr int kSize = 23;
constexpr Slice kContact{0, 4};       // detected, 1 or 0
constexpr Slice kPhase{4, 4};         // of the scheduled stance or swing
constexpr Slice kScheduled{8, 4};     // the gait's contact, 1 or 0
constexpr Slice kSurprise{12, 4};     // detected - scheduled: +1 early, -1 late
constexpr Slice kProbability{16, 4};  // the fused contact probability
constexpr Slice kGroundPlane{20, 3};  // (a, b, c) of z = a + b x + c y, world
}  // namespace leg_state
using LegStateVector = Eigen::Matrix<double, leg_state::kSize, 1>;

// The MPC's plan as the MPC publishes it: the forces of its k steps
// (world, on the robot, step-major), the footholds it planned with, then
// when and with which step it planned. The rest of the MPC's state follows.
struct PlanLayout {
  int horizon;
  int forces() const { return 0; }
  int footholds() const { return 12 * horizon; }
  int solve_time() const { return 12 * horizon + 12; }
  int status() const { return solve_time() + 1; }
  int time() const { return solve_time() + 2; }
  int step() const { return solve_time() + 3; }
  int surprise() const { return solve_time() + 4; }
  int regular_time() const { return surprise() + 4; }
  int size() const { return regular_time() + 1; }
};

// The current step's forces of a plan made at `plan_time` with steps of
// `step` seconds (the last step's past the horizon; before the first plan,
// plan_time is -inf and the first step's).
LegRows PlannedForcesAt(const double* plan, const PlanLayout& layout, double t);

// The memory of the tick: the leg law's lift-off points and last contacts,
// then the detector's state.
namespace tick_memory {
constexpr Slice kLiftoff{0, 12};
constexpr Slice kLastContact{12, 4};
constexpr Slice kDetector{16, detector_state::kSize};
constexpr int kSize = 16 + detector_state::kSize;
}  // namespace tick_memory
using TickMemoryVector = Eigen::Matrix<double, tick_memory::kSize, 1>;

class LegController {
 public:
  LegController(std::shared_ptr<LegKinematics> kinematics, const LegControlConfig& control,
                const ContactDetectionConfig& detection, double foot_radius, int horizon);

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
  PlanLayout layout_;
};

}  // namespace cheetah3
