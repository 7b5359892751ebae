// Ground-force control of Sec. II-E (eq. 4), plus a Cartesian damping of the
// foot towards the velocity it has relative to the body while it stands
// still (the MIT code's stance gains). The paper's f is the force the foot
// applies; here it is the reaction on the robot (the MPC's plan), hence the
// sign. The leg's own Coriolis and gravity torque is added: without it the
// leg's weight (3.6 kg on the Cheetah 3) shifts the realised foot force by
// J^-T G, about 7 N per foot when standing. With the damping a foot on the
// ground feels nothing; one that slips, or leaves the ground while eq. 4
// still pushes it, is held back instead of whipping.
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
