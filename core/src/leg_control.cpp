#include "cheetah3/leg_control.hpp"

#include <algorithm>

#include "cheetah3/stance_leg_law.hpp"
#include "cheetah3/swing_trajectory.hpp"

namespace cheetah3 {

LegControlLaw::LegControlLaw(std::shared_ptr<LegKinematics> kinematics, const LegControlConfig& config)
    : kinematics_(std::move(kinematics)), config_(config) {}

JointVector LegControlLaw::Update(const RobotStateVector& robot_state, const LegSchedule& schedule,
                                  const LegRows& foot_forces, const LegRows& footholds, const Vector4& contact_input,
                                  LegControlMemory& memory) const {
  const RobotState robot(robot_state);
  const LegState& legs =
      kinematics_->Evaluate(robot.joint_positions, robot.joint_velocities, robot.GravityInBody(config_.gravity));
  const Matrix3& rotation = robot.rotation;
  const Vector3& omega = robot.angular_velocity;
  JointVector torques;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vector3 foot_world = robot.position + rotation * legs.foot_positions.row(leg).transpose();
    const bool contact = contact_input[leg] > 0.5;
    const bool late = schedule.contact[leg] > 0.5 && !contact;
    // A foot's swing starts where it was when it left the ground.
    if (memory.last_contact[leg] != 0.0 && !contact) {
      memory.liftoff.row(leg) = foot_world.transpose();
    }
    Vector3 torque;
    Vector3 reference_world;
    if (contact) {
      // How the foot moves relative to the body while it stands still.
      const Vector3 relative = foot_world - robot.position;
      const Vector3 planted = -(rotation.transpose() * (robot.linear_velocity + omega.cross(relative)));
      torque =
          StanceLegTorques(legs, leg, rotation, foot_forces.row(leg).transpose(), planted, config_.stance.foot_damping);
      reference_world = foot_world;
    } else {
      // the reference relative to the (moving, turning) body, in its axes
      SwingReference body;
      if (late) {
        // A late foot goes on down from where its swing target last was.
        const Vector3 down(0.0, 0.0, -config_.contact_detection.late_touchdown_speed);
        reference_world = memory.swing_targets.row(leg).transpose() + down * config_.period;
        body = InBodyFrame({reference_world, down, Vector3::Zero()}, robot.position, rotation, robot.linear_velocity,
                           omega);
      } else if (schedule.stance_duration[leg] <= 0.0) {
        // A leg that never touches down in this gait is held below its hip;
        // its swing, when a gait puts it down, starts where it is held.
        body.position = config_.hip_positions.row(leg).transpose() - Vector3(0.0, 0.0, config_.swing.raised_foot_depth);
        body.velocity.setZero();
        body.acceleration.setZero();
        reference_world = robot.position + rotation * body.position;
        memory.liftoff.row(leg) = foot_world.transpose();
      } else {
        const SwingReference swing =
            SwingTrajectory(memory.liftoff.row(leg).transpose(), footholds.row(leg).transpose(), schedule.swing_height,
                            schedule.phase[leg], schedule.swing_duration[leg], schedule.horizontal_fraction,
                            config_.swing.horizontal_ramp_fraction);
        reference_world = swing.position;
        body = InBodyFrame(swing, robot.position, rotation, robot.linear_velocity, omega);
      }
      torque = SwingLegTorques(legs, leg, body.position, body.velocity, body.acceleration, config_.swing);
    }
    for (int joint = 0; joint < 3; ++joint) {
      const double limit = config_.effort_limits[3 * leg + joint];
      torques[3 * leg + joint] = std::min(std::max(torque[joint], -limit), limit);
    }
    memory.swing_targets.row(leg) = reference_world.transpose();
    memory.last_contact[leg] = contact ? 1.0 : 0.0;
  }
  return torques;
}

}  // namespace cheetah3
