# A robot's first stand-up, through the operator modes (run with:
# cheetah3 hardware diagrams/scenarios/hardware_stand_up.yaml --emulate --out DIR,
# or against `cheetah3 emulate` with a hardware section naming its buses):
# lying folded and limp, stand up in joint space on the motors' PD, hand over
# to the MPC, trot, stand, lie down, and end in the damped stop.
duration: 14.0
controller:
  leg_control_period: 0.002
  mpc: {step: 0.032, planner: process}
commands:
  - {time: 0.0, gait: stand, mode: passive}
  - {time: 0.5, gait: stand, mode: stand_up}
  - {time: 2.5, gait: stand, mode: locomotion}
  - {time: 3.5, gait: trot}
  - {time: 4.5, gait: trot, vx: 0.5}
  - {time: 9.0, gait: stand}
  - {time: 10.5, gait: stand, mode: lie_down}
  - {time: 13.0, gait: stand, mode: damped_stop}
