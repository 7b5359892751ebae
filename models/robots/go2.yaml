# Unitree Go2, from example-robot-data 6.0.0 (go2_description/urdf/go2.urdf).
# Its URDF declares no transmissions, and its collision shapes are meshes:
# the canonical copy gives the body the box below and the feet spheres.
urdf: package://example-robot-data/robots/go2_description/urdf/go2.urdf
body_link: base
legs: {FR: FR, FL: FL, HR: RR, HL: RL}
joints: {abad: "{leg}_hip_joint", hip: "{leg}_thigh_joint", knee: "{leg}_calf_joint"}
joint_signs: [1, -1, -1]  # Unitree's thigh and calf turn about +y
foot_link: "{leg}_foot"
foot_radius: 0.022
body_size: [0.38, 0.093, 0.114]  # m, the body's bounding box (the Go1's, 0.376 long, as near)
# the URDF's rotor links (0.089 kg, 1.11842e-4 kg m^2 about the spin axis)
rotor_inertias: [1.11842e-4, 1.11842e-4, 1.11842e-4]
# 6.33:1 in every motor; the knee's effort limit (45.43 N m against 23.7)
# and speed limit (15.7 rad/s against 30.1) say 1.917 times that at the knee
gear_ratios: [6.33, 6.33, 12.14]
nominal_body_height: 0.29  # m: 63 % of thigh + shank, as the Cheetah 3
# effort over gear ratio; torque constant from the no-load speed at the
# 28.8 V battery; resistance estimated as for the Go1
actuators:  # on the gear_ratios above
  motor_torque_limit: 3.744
  torque_constant: 0.0756
  resistance: 0.35
  voltage: 28.8
# At the Froude-scaled MPC step (26 ms for the trot) the Go2's trot of
# diagrams/scenarios/robots/go2.yaml went forward at 0.62 m/s for 0.75 and
# pitched to 21.5 deg; at two steps a segment, 0.76 m/s and 6.0 deg.
mpc_steps_per_segment: 2
# Its MPC plans on the body with the feet planted, as the Go1's (go1.yaml):
# on the composite body (2.5 times the planted roll inertia) standing on
# ground truth lost stability from a 9 ms MPC step, below its own 13 ms
# (analysis/standing_boundaries.py); the 0.75 m/s trot is as before (0.53
# deg roll, 4.6 pitch; 0.58 and 4.6).
controller:
  mpc: {lumped_inertia: planted}
