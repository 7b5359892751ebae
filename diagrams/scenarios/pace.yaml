# Pace (lateral pairs): 1.0 m/s forward.
duration: 8.0
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: pace}
  - {time: 1.5, gait: pace, vx: 1.0}
