// The per-tick leg controller: per leg, swing control (eq. 1-3) along the
// swing trajectory, or ground-force control (eq. 4) of the MPC's force, by
// the detected contact; a foot that is late for its stance keeps moving
// down; a leg that never touches down in its gait is held below its hip.
#pragma once

#include <memory>

#include "cheetah3/config_structs.hpp"  // SwingConfig, StanceConfig, ContactDetectionConfig, generated
#include "cheetah3/leg_kinematics.hpp"
#include "cheetah3/robot_state.hpp"
#include "cheetah3/swing_leg_law.hpp"

namespace cheetah3 {

// What the law is built from: the controller configuration's parts it reads
// (cheetah3.controller_config's, their structs generated from it: the swing
// law's gains, ramp and raised-foot depth; the stance damping; the contact
// detector's late_touchdown_speed) and the robot's.
struct LegControlConfig {
  SwingConfig swing;
  StanceConfig stance;
  ContactDetectionConfig contact_detection;
  double period;              // s, of the control tick
  double gravity;             // m/s^2
  JointVector effort_limits;  // N m
  LegRows hip_positions;      // body frame (m): a leg that never lands is held swing.raised_foot_depth below its hip
};

// What the gait clock says of each leg now.
struct LegSchedule {
  Vector4 contact = Vector4::Zero();          // 1 scheduled stance, 0 swing
  Vector4 phase = Vector4::Zero();            // progress through the stance or swing, [0, 1]
  Vector4 stance_duration = Vector4::Zero();  // s
  Vector4 swing_duration = Vector4::Zero();   // s
  double swing_height = 0.0;                  // m
  double horizontal_fraction = 1.0;
};

// What the controller remembers between ticks.
struct LegControlMemory {
  LegRows liftoff = LegRows::Zero();        // world: where each foot left the ground
  Vector4 last_contact = -Vector4::Ones();  // the contact of the last tick; -1 before the first
  LegRows swing_targets = LegRows::Zero();  // world: each foot's last reference (its position in stance)
};

class LegControlLaw {
 public:
  LegControlLaw(std::shared_ptr<LegKinematics> kinematics, const LegControlConfig& config);

  // One tick: the joint torques (canonical order, clipped to the effort
  // limits) for the robot state, the schedule, the planned forces of the
  // current MPC step (world, on the robot), the footholds (world) and the
  // detected contacts; updates `memory`.
  JointVector Update(const RobotStateVector& robot_state, const LegSchedule& schedule, const LegRows& foot_forces,
                     const LegRows& footholds, const Vector4& contact, LegControlMemory& memory) const;

  const LegControlConfig& config() const { return config_; }

 private:
  std::shared_ptr<LegKinematics> kinematics_;
  LegControlConfig config_;
};

}  // namespace cheetah3
