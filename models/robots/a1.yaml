# Unitree A1, from example-robot-data 6.0.0 (a1_description/urdf/a1.urdf).
# Its URDF declares no transmissions and no rotor links.
urdf: package://example-robot-data/robots/a1_description/urdf/a1.urdf
body_link: trunk
legs: {FR: FR, FL: FL, HR: RR, HL: RL}
joints: {abad: "{leg}_hip_joint", hip: "{leg}_thigh_joint", knee: "{leg}_calf_joint"}
joint_signs: [1, -1, -1]  # Unitree's thigh and calf turn about +y
foot_link: "{leg}_foot"
foot_radius: 0.02
# not published for the A1: the Go1's rotor (the same motor family)
rotor_inertias: [1.11842e-4, 1.11842e-4, 1.11842e-4]
gear_ratios: [9.1, 9.1, 9.1]  # Unitree's A1 motor, every joint
nominal_body_height: 0.27  # m: 63 % of thigh + shank, as the Cheetah 3
# the URDF's limits: 33.5 N m and 21 rad/s at every joint, at the 21.6 V
# battery (torque constant from the no-load speed, resistance estimated as
# for the Go1)
actuators:  # on the gear_ratios above
  motor_torque_limit: 3.681
  torque_constant: 0.0565
  resistance: 0.2
  voltage: 21.6
# At the Froude-scaled MPC step (26 ms for the trot) the A1's trot of
# diagrams/scenarios/robots/a1.yaml rolled to 6.2 deg and pitched to 9.2,
# and went sideways at 0.40 m/s for 0.36; at two steps a segment, 1.9 and
# 6.9 deg, and 0.36 m/s (as the Go1, models/robots/go1.yaml).
mpc_steps_per_segment: 2
