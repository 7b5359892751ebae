// Ground-force control of Sec. II-E (eq. 4), plus a Cartesian damping of the
// foot towards the velocity it has relative to the body while it stands
// still (the MIT code's stance gains).
#pragma once

#include "cheetah3/leg_kinematics.hpp"

namespace cheetah3 {

// tau = C qdot + G - J^T R^T f + d J^T (v_planted - v): foot `leg` pushes so
// that the ground pushes back on the robot with `force_world` (world frame,
// the MPC's plan); `planted_velocity` is the foot's body-frame velocity
// relative to the body were it standing still, -R^T (v + omega x r), and
// `foot_damping` d (N s/m; 0 for eq. 4 alone).
Vector3 StanceLegTorques(const LegState& legs, int leg, const Matrix3& rotation, const Vector3& force_world,
                         const Vector3& planted_velocity, double foot_damping);

}  // namespace cheetah3
