# ODRI Solo12 (Grimminger et al., RA-L 2020), from example-robot-data 6.0.0
# (solo_description/robots/solo12.urdf). Its URDF's joint limits (+-10 rad),
# efforts (1000 N m) and speeds (1000 rad/s) are placeholders and its
# collision shapes meshes, so the limits and the body box come from here.
urdf: package://example-robot-data/robots/solo_description/robots/solo12.urdf
body_link: base_link
legs: {FR: FR, FL: FL, HR: HR, HL: HL}
joints: {abad: "{leg}_HAA", hip: "{leg}_HFE", knee: "{leg}_KFE"}
joint_signs: [1, -1, -1]  # HFE and KFE turn about +y
# the hind knees bend in front of the feet (the package's standing pose:
# HFE -0.8, KFE +1.6 rad on the hind legs, +0.8 and -1.6 on the front)
knees_forward: [HR, HL]
foot_link: "{leg}_FOOT"
foot_radius: 0.016  # an estimate of its rubber foot
body_size: [0.40, 0.12, 0.05]  # m, an estimate of its shell's bounding box
# its motors: 9:1 belt drives; rotor inertia an estimate for a 40 mm
# outrunner (not in the URDF)
gear_ratios: [9.0, 9.0, 9.0]
rotor_inertias: [6.0e-6, 6.0e-6, 6.0e-6]
# 0.025 N m/A and 12 A at the motor, 9:1: 2.7 N m at every joint; the
# actuator model's no-load speed at 24 V, V / (2 K_t N), 53 rad/s
effort_limits: [2.7, 2.7, 2.7]
velocity_limits: [50.0, 50.0, 50.0]
# estimates, for a leg whose knee bends behind the foot (mirrored on the hind legs)
joint_limits: [[-1.2, 1.2], [-3.0, 3.0], [0.1, 3.0]]
nominal_body_height: 0.235  # m, the package's standing pose
actuators:  # on the gear_ratios above
  motor_torque_limit: 0.3
  torque_constant: 0.025
  resistance: 0.3  # an estimate
  voltage: 24.0
# two MPC steps a segment, as the Unitree robots (not tried at one)
mpc_steps_per_segment: 2
