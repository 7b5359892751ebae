# Every moving gait in turn while walking at 1 m/s, then back to a stand:
# stand, trot, flying trot, bound, gallop, trot, stand. Each change waits for
# the end of the current gait's cycle.
duration: 16.0
commands:
  - {time: 0.0, gait: stand}
  - {time: 1.0, gait: trot}
  - {time: 2.0, gait: trot, vx: 1.0}
  - {time: 4.0, gait: flying_trot, vx: 1.0}
  - {time: 6.0, gait: bound, vx: 1.0}
  - {time: 8.0, gait: gallop, vx: 1.0}
  - {time: 10.0, gait: trot, vx: 1.0}
  - {time: 12.0, gait: trot}
  - {time: 14.0, gait: stand}
