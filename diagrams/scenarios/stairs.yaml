# Blind stair climbing (the paper's Sec. V-C): a flying trot at 0.5 m/s up 4
# full-size steps (16 cm rise, 30 cm tread), across a landing and back down,
# with 15 loose pieces of debris scattered over the stairs. The controller is
# told nothing of the stairs except a higher swing; contact detection and
# the ground plane through its footholds do the rest.
duration: 14.0
state_source: estimator
command_limits: {acceleration: 0.5}
terrain:
  kind: stairs
  stairs: {start: 1.0, steps: 4, rise: 0.16, tread: 0.30, landing: 1.2}
  debris: {count: 15, size: [0.10, 0.08, 0.03], mass: 0.3, region: [0.6, 4.0, -0.3, 0.3], seed: 2}
controller:
  swing: {swing_height: 0.2}
commands:
  - {time: 0.0, gait: trot}
  - {time: 0.5, gait: flying_trot, vx: 0.5}
