# ANYbotics ANYmal C, from example-robot-data 6.0.0
# (anymal_c_simple_description/urdf/anymal.urdf). Its leg joint frames are
# turned differently on each leg, but in the body frame every HAA turns
# about +x and every HFE and KFE about +y. At q = 0 its shanks point 0.088 m
# forward (front legs) or back (hind) of straight down; the standing pose
# solves for that.
urdf: package://example-robot-data/robots/anymal_c_simple_description/urdf/anymal.urdf
body_link: base
legs: {FR: RF, FL: LF, HR: RH, HL: LH}
joints: {abad: "{leg}_HAA", hip: "{leg}_HFE", knee: "{leg}_KFE"}
joint_signs: [1, -1, -1]
# the hind knees bend in front of the feet (the package's standing pose: HFE
# -0.7, KFE +1.0 rad on the hind legs, +0.7 and -1.0 on the front)
knees_forward: [HR, HL]
foot_link: "{leg}_FOOT"
foot_radius: 0.03  # the URDF's foot sphere
# the URDF's HFE and KFE limits (+-3 pi) are placeholders; estimates here
# for a leg whose knee bends behind the foot (the HAA's asymmetric limits kept)
joint_limits: [null, [-3.0, 3.0], [0.1, 2.6]]
# ANYdrive: 50:1 behind a series spring; rotor inertia an estimate (the
# spring decouples it from the joint at speed)
gear_ratios: [50.0, 50.0, 50.0]
rotor_inertias: [1.0e-5, 1.0e-5, 1.0e-5]
nominal_body_height: 0.5  # m (the package's standing pose: 0.528)
# the URDF's 80 N m and 7.5 rad/s at every joint, at 48 V: motor torque
# 80 / 50, torque constant from the no-load speed, resistance estimated as
# for the Unitree robots
actuators:  # on the gear_ratios above
  motor_torque_limit: 1.6
  torque_constant: 0.064
  resistance: 1.15
  voltage: 48.0
# At the Froude-scaled MPC step (32 ms for the trot) its trot of
# diagrams/scenarios/robots/anymal_c.yaml rolled to 13.6 deg and pitched to
# 10.1; at two steps a segment (16 ms), 2.1 and 5.6 deg.
mpc_steps_per_segment: 2
# Its legs hang below the body as the Go1's do: on the composite body (the
# legs turning with it as if welded) standing lost stability from a 7 ms MPC
# step, predicted and simulated (analysis/standing_boundaries.py), and at its
# own 16 ms it swayed in roll 0.80 deg rms after a push; on the planted body
# 0.0005 deg.
controller:
  mpc: {lumped_inertia: planted}
