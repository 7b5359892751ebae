# HyQ (hyq.yaml, beside this file) on the estimator, as every robot of
# diagrams/scenarios/robots/: stand, then trot forward at Froude number 0.2
# (v^2 / (g h) with h its standing height, 0.54 m: 1.03 m/s), sideways at
# half that, and turn in place at 90 deg/s, on the controller scaled from
# the Cheetah 3's.
#   .venv/bin/cheetah3 simulate examples/add_your_robot/trot.yaml --out out/hyq
robot: hyq.yaml
duration: 13.0
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: trot}
  - {time: 1.0, gait: trot, vx: 1.03}
  - {time: 5.0, gait: trot, vy: 0.51}
  - {time: 9.0, gait: trot, yaw_rate: 1.5708}
