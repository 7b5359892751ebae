// Swing-leg control of Sec. II-D: eq. 1 with the feedforward of eq. 2 and
// the gain scaling of eq. 3, per leg, in body-frame quantities.
#pragma once

#include "cheetah3/config_structs.hpp"  // SwingConfig, generated
#include "cheetah3/leg_kinematics.hpp"

namespace cheetah3 {

// tau = J^T [Kp (p_ref - p) + Kd (v_ref - v)] + J^T Lambda (a_ref - Jdot qdot)
// + C qdot + G, with Kp = omega^2 Lambda_ii, Kd = 2 zeta omega Lambda_ii (the
// diagonal of Lambda; omega the swing's natural_frequency per body axis,
// zeta its damping_ratio); references relative to the body, in body axes.
Vector3 SwingLegTorques(const LegState& legs, int leg, const Vector3& position_reference,
                        const Vector3& velocity_reference, const Vector3& acceleration_reference,
                        const SwingConfig& swing);

}  // namespace cheetah3
