# Gallop up to 3.0 m/s with the Cheetah 3's 15 rad/s legs (65 V).
duration: 12.0
command_limits: {acceleration: 1.0}
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: trot}
  - {time: 1.0, gait: trot, vx: 1.0}
  - {time: 2.5, gait: gallop, vx: 1.0}
  - {time: 3.5, gait: gallop, vx: 3.0}
