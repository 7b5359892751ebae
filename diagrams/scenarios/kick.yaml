# Trotting in place on the estimator, the body is kicked sideways (600 N for
# 0.1 s: 60 N s, more than 1 m/s of sideways speed) and recovers (the
# paper's Sec. V-C and Fig. 7).
duration: 6.0
state_source: estimator
commands:
  - {time: 0.0, gait: trot}
disturbances:
  - {time: 3.0, duration: 0.1, force: [0.0, 600.0, 0.0]}
