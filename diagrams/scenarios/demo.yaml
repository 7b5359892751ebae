# The README's demo (`make demo`): stand up from a crouch, trot forward at
# 1 m/s, sideways, then turn in place.
duration: 12.0
initial_body_height: 0.35
commands:
  - {time: 0.0, gait: stand, body_height: 0.45}
  - {time: 1.0, gait: trot}
  - {time: 2.0, gait: trot, vx: 1.0}
  - {time: 6.0, gait: trot, vy: 0.5}
  - {time: 9.0, gait: trot, yaw_rate: 1.5708}
