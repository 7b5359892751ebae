# Bound (90 ms stance, 210 ms swing): 2.5 m/s forward, then 180 deg/s in place.
duration: 14.0
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: bound}
  - {time: 1.5, gait: bound, vx: 2.5}
  - {time: 7.5, gait: bound}
  - {time: 9.5, gait: bound, yaw_rate: 3.1416}
