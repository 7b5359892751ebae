# Flying trot (the trot with a flight phase): up to 1.7 m/s, then a spin in
# place at 180 deg/s (the paper's Sec. V-B).
duration: 12.0
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: flying_trot}
  - {time: 1.5, gait: flying_trot, vx: 1.7}
  - {time: 6.0, gait: flying_trot}
  - {time: 7.5, gait: flying_trot, yaw_rate: 3.1416}
