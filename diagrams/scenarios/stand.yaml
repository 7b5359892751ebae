# Stand still at the commanded height for 10 s.
duration: 10.0
commands:
  - {time: 0.0, gait: stand, body_height: 0.45}
