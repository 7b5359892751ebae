# IIT's HyQ, from example-robot-data 6.0.0
# (hyq_description/robots/hyq_no_sensors.urdf): the robot of the
# walkthrough "Add your robot" (docs/robots.md), written from its URDF alone. The rest comes
# from the URDF: masses, inertias, joint limits, foot spheres (0.02175 m),
# the standing height (the
# rule's: hips at 63 % of the 0.696 m leg, 0.54 m) and the actuators (from
# the URDF's 150 N m and 12 rad/s), each derived value noted when loaded.
urdf: package://example-robot-data/robots/hyq_description/robots/hyq_no_sensors.urdf
body_link: trunk  # welded to a massless base_link, which the canonical copy drops
legs: {FR: rf, FL: lf, HR: rh, HL: lh}
joints: {abad: "{leg}_haa_joint", hip: "{leg}_hfe_joint", knee: "{leg}_kfe_joint"}
foot_link: "{leg}_foot"
# the left HAA joints turn about -x in the body frame, the right ones about
# +x; every HFE and KFE about +y (the loader names these signs when wrong)
joint_signs: {FR: [1, -1, -1], FL: [-1, -1, -1], HR: [1, -1, -1], HL: [-1, -1, -1]}
# hydraulic, direct drive: no rotor behind a gearbox. The URDF's
# transmissions say 1:1 too; written here, the loader's note that 1:1 may be
# a ROS placeholder is not needed.
rotor_inertias: [0.0, 0.0, 0.0]
gear_ratios: [1.0, 1.0, 1.0]
# Actuators left out: each joint's from the URDF's 150 N m and 12 rad/s. A
# HyQ whose ab/ad is electric behind 100:1 (gear_ratios: [100, 1, 1]) gets
# each joint its own too; or, written out (tests/test_mixed_actuators.py):
#   actuators:
#     abad: {torque_limit: 150, no_load_speed: 12}
#     hip: {motor: none, torque_limit: 150, speed_limit: 12}
#     knee: {motor: none, torque_limit: 150, speed_limit: 12}
body_size: [0.9, 0.35, 0.15]  # m, an estimate around the hips (its collision shape is a mesh)
# At the Froude-scaled MPC step (33 ms for the trot) its trot went sideways
# at 0.59 m/s for 0.51 and forward at 0.24, pitching to 17.8 deg; at two
# steps a segment (17 ms, horizon 20), 0.50 m/s, 2.6 and 4.0 deg (as the
# Go1's and the ANYmal's, models/robots/).
mpc_steps_per_segment: 2
