# A blind 5 cm step down while trotting at 0.8 m/s: the feet that reach past
# the edge land late and keep moving down until they touch.
duration: 6.0
terrain:
  kind: step
  step: {position: 1.5, height: -0.05}
commands:
  - {time: 0.0, gait: trot}
  - {time: 0.5, gait: trot, vx: 0.8}
