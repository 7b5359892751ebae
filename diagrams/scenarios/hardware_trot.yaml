# The hardware loop (run with: cheetah3 hardware diagrams/scenarios/hardware_trot.yaml --emulate --out DIR):
# stand, then trot at 0.5 m/s, at a 500 Hz leg loop (the Mini Cheetah's rate)
# and a 32 ms MPC step (a multiple of 2 ms). At 1 kHz the emulated robot
# trots too, but the host's compute per tick (p50 0.68 ms, p99 2.3 ms, the
# MPC's solves in the tick) does not yet fit a 1 ms period on a robot.
duration: 12.0
controller:
  leg_control_period: 0.002
  mpc: {dt: 0.032}
commands:
  - {time: 0.0, gait: stand}
  - {time: 1.0, gait: trot}
  - {time: 2.0, gait: trot, vx: 0.5}
