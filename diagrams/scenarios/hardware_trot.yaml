# The hardware loop (run with: cheetah3 hardware diagrams/scenarios/hardware_trot.yaml --emulate --out DIR):
# stand, then trot at 0.5 m/s, at a 500 Hz leg loop (the Mini Cheetah's rate)
# and a 32 ms MPC step (a multiple of 2 ms). The MPC plans in a process of
# its own beside the loop (controller.mpc.planner: process), which takes its plans
# as they arrive; analysis/bench_hardware_loop.py times the loop at 1 kHz
# and 500 Hz with the emulator in its own process, the MPC beside the loop
# and inside it (controller.mpc.planner: in_loop), side by side.
duration: 12.0
controller:
  leg_control_period: 0.002
  mpc: {step: 0.032, planner: process}
commands:
  - {time: 0.0, gait: stand}
  - {time: 1.0, gait: trot}
  - {time: 2.0, gait: trot, vx: 0.5}
