# Bounding in place with the left and right feet 10 cm apart, on the
# estimator, with a 10 N s sideways push at 5 s (the paper's Sec. V-E: 10 cm
# indefinitely; 5 cm lasted about ten steps).
duration: 20.0
state_source: estimator
controller: {swing: {stance_width: 0.10}}
commands:
  - {time: 0.0, gait: stand}
  - {time: 0.5, gait: bound}
disturbances:
  - {time: 5.0, duration: 0.1, force: [0.0, 100.0, 0.0]}
