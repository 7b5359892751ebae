# Unitree Go1, from example-robot-data 6.0.0 (go1_description/urdf/go1.urdf).
urdf: package://example-robot-data/robots/go1_description/urdf/go1.urdf
body_link: trunk
legs: {FR: FR, FL: FL, HR: RR, HL: RL}
joints: {abad: "{leg}_hip_joint", hip: "{leg}_thigh_joint", knee: "{leg}_calf_joint"}
# Unitree's thigh and calf turn about +y; the canonical hip and knee about -y
joint_signs: [1, -1, -1]
foot_link: "{leg}_foot"
foot_radius: 0.02  # the URDF's foot sphere
# the URDF's rotor links: 0.089 kg each, 1.11842e-4 kg m^2 about the spin
# axis (they are welded to their links, so their spin inertia is added here)
rotor_inertias: [1.11842e-4, 1.11842e-4, 1.11842e-4]
# 6.33:1 planetary in every motor; the knee's linkage adds 1.5:1 (the URDF's
# knee effort limit, 35.55 N m, is 1.5 times the others' 23.7 N m)
gear_ratios: [6.33, 6.33, 9.495]
nominal_body_height: 0.29  # m: the legs at the Cheetah 3's extension (63 % of thigh + shank)
# motor torque limit: the URDF's effort limits over the gear ratios
# (23.7 / 6.33 = 35.55 / 9.495 = 3.74 N m); torque constant: chosen so that
# the model's no-load speed V / (2 K_t N) is the URDF's velocity limit
# (30.1 rad/s at the hips, 20.1 at the knee) at the 24 V battery;
# resistance: an estimate that keeps the full torque up to 60 % of it
actuators:  # on the gear_ratios above
  motor_torque_limit: 3.744
  torque_constant: 0.063
  resistance: 0.24
  voltage: 24.0
# At the Froude-scaled MPC step (26 ms for the trot) the Go1's trot on the
# estimator rolled to 44 deg and pitched to 31 deg while speeding up; at
# half of it (13 ms, the horizon 20 steps: the same 0.26 s), 0.6 and 3.8 deg.
mpc_steps_per_segment: 2
# Its legs are 58 % of its mass and hang below the body: the composite body
# (the legs turning with it as if welded) has 2.4 times the roll inertia that
# a moment on the body meets with the feet planted (0.130 against 0.054
# kg m^2), and on it the MPC's law overshoots every roll correction: standing
# on ground truth lost stability from a 10 ms MPC step (analysis/
# standing_boundaries.py), and at its own 13 ms swayed in roll at 38 Hz,
# 0.5 deg rms. On the planted body that sway decays by 0.87 a step, and the
# 0.75 m/s trot is as before (0.50 deg roll, 4.6 pitch; 0.52 and 4.7).
controller:
  mpc: {lumped_inertia: planted}
