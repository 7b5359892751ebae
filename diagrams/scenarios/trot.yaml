# Trot from rest to 1.0 m/s forward, then 0.5 m/s sideways, then turn at
# 90 deg/s in place.
duration: 20.0
commands:
  - {time: 0.0, gait: trot}
  - {time: 1.0, gait: trot, vx: 1.0}
  - {time: 8.0, gait: trot, vy: 0.5}
  - {time: 14.0, gait: trot, yaw_rate: 1.5708}
