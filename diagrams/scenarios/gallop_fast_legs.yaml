# Gallop with legs twice as fast (30 rad/s no-load speed: 130 V on the same
# motors), towards the paper's 6 m/s simulation result.
duration: 14.0
command_limits: {acceleration: 1.0}
actuators: {voltage: 130.0}
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: trot}
  - {time: 1.0, gait: trot, vx: 1.0}
  - {time: 2.5, gait: gallop, vx: 1.0}
  - {time: 3.5, gait: gallop, vx: 6.0}
