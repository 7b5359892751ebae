# The hardware loop (run with: cheetah3 hardware diagrams/scenarios/hardware_trot.yaml --emulate --out DIR):
# stand, then trot at 0.5 m/s, at a 500 Hz leg loop (the Mini Cheetah's rate)
# and a 32 ms MPC step (a multiple of 2 ms). At 1 kHz the emulated robot
# trots too, and the host's compute per tick fits a 1 ms period at its median
# (p50 0.53 ms), but not on the ticks that also plan (p99 2.1 ms: the MPC's
# update, about 1.4 ms, runs inside the tick), so 3.8 % of 1 ms periods run
# long (0.5 % at 500 Hz; analysis/bench_hardware_loop.py).
duration: 12.0
controller:
  leg_control_period: 0.002
  mpc: {dt: 0.032}
commands:
  - {time: 0.0, gait: stand}
  - {time: 1.0, gait: trot}
  - {time: 2.0, gait: trot, vx: 0.5}
