# The ANYbotics ANYmal C on the estimator: stand, then trot forward at Froude
# number 0.2 (v^2 / (g h) with h its standing height, 0.5 m: 0.99 m/s), sideways
# at half that, and turn in place at 90 deg/s, on the controller scaled
# from the Cheetah 3's (cheetah3.controller_scaling).
robot: anymal_c
duration: 13.0
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: trot}
  - {time: 1.0, gait: trot, vx: 0.99}
  - {time: 5.0, gait: trot, vy: 0.5}
  - {time: 9.0, gait: trot, yaw_rate: 1.5708}
