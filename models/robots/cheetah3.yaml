# MIT Cheetah 3 (Bledt et al., IROS 2018): the model generated from its
# published parameters by models/generate_mit_urdf.py, already in this
# code base's conventions (names, axes, transmissions, foot spheres).
urdf: ../cheetah3.urdf
canonical: true
nominal_body_height: 0.45  # m, the paper's standing height
# the actuator model's constants (cheetah3.robot.actuator_model): the MIT
# ActuatorModel's for the Cheetah 3
actuators:  # on the gear ratios of the URDF's transmissions
  motor_torque_limit: 27.2
  torque_constant: 0.266
  resistance: 0.45
  voltage: 65.0
