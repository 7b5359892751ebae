# A robot's first stand on its stand (docs/hardware.md, "Bringing up a robot"): lying
# folded and limp, stand up in joint space on the motors' PD, hold it, lie
# down, damped stop. The MPC never takes over (no locomotion mode).
duration: 9.0
controller:
  leg_control_period: 0.002
  mpc: {step: 0.032, planner: process}
commands:
  - {time: 0.0, gait: stand, mode: passive}
  - {time: 1.0, gait: stand, mode: stand_up}
  - {time: 5.0, gait: stand, mode: lie_down}
  - {time: 8.0, gait: stand, mode: damped_stop}
