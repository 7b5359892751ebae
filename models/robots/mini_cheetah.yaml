# MIT Mini Cheetah (Katz et al., ICRA 2019): the model generated from its
# published parameters by models/generate_mit_urdf.py, in this code base's
# conventions (names, axes, transmissions, foot spheres).
urdf: ../mini_cheetah.urdf
canonical: true
nominal_body_height: 0.29  # m, the MIT controller's standing height
# the MIT ActuatorModel's constants for the Mini Cheetah: 3 N m at the motor
# (18/18/28 N m at the joints; the URDF's effort limits, the SpineBoard's
# 17/17/26, clamp below that), KT 0.05 N m/A, R 0.173 ohm, 24 V
actuators:  # on the gear ratios of the URDF's transmissions
  motor_torque_limit: 3.0
  torque_constant: 0.05
  resistance: 0.173
  voltage: 24.0
# as the Unitree robots (models/robots/go1.yaml): two MPC steps a segment
mpc_steps_per_segment: 2
