# Three-legged gait (front right leg held up): 0.5 m/s forward for 20 s.
duration: 22.0
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: three_legged}
  - {time: 1.5, gait: three_legged, vx: 0.5}
