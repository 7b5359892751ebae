# Pronk (150 ms stance, 350 ms flight) in place for 30 s.
duration: 30.0
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: pronk}
