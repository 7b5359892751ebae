# The Mini Cheetah's hardware loop (run with: cheetah3 hardware
# diagrams/scenarios/hardware_mini_cheetah.yaml --emulate --out DIR): one leg
# per bus (ids 1 ab/ad, 2 hip, 3 knee), the Mini Cheetah motors' CAN ranges
# (+-12.5 rad, +-65 rad/s, kp 0-500, kd 0-5, +-18 N m at the actuator) and
# the knee's 1.555:1 belt after its actuator, and the motors mounted as on the
# MIT robot: signs per leg (ab/ad -1, -1, +1, +1; hip and knee -1, +1, -1, +1
# for FR, FL, HR, HL) and zero offsets (hips +-pi/2, knees +-4.35 rad), as
# MIT's host code converts them (the emulator takes the same layout); stand,
# then trot at 0.5 m/s.
# The leg loop runs at 1 kHz, as on the Cheetah 3. At the MIT Mini
# Cheetah's 500 Hz (leg_control_period 0.002 and a 14 ms MPC step) its MPC
# inside the tick held the loop up to 40-60 ms: its standing plans (20 steps
# of four feet, 240 forces) took 12-48 ms, because Pinocchio's OpenMP ran the
# core's condensed cost on a thread pool (24 ms for 2); with the core single-
# threaded they take 5.5-7 ms, and the planner process keeps them off the
# loop. Such stalls are where earlier emulated runs at 500 Hz fell.
robot: mini_cheetah
duration: 8.0
controller:
  mpc: {planner: process}
commands:
  - {time: 0.0, gait: stand}
  - {time: 1.0, gait: trot}
  - {time: 2.0, gait: trot, vx: 0.5}
hardware:
  ranges: mini_cheetah
  transmissions: [1.0, 1.0, 1.555]
  # canonical order: FR, FL, HR, HL, each ab/ad, hip, knee
  directions: [-1, -1, -1, -1, 1, 1, 1, -1, -1, 1, 1, 1]
  offsets: [0.0, 1.5708, 4.35, 0.0, -1.5708, -4.35, 0.0, -1.5708, -4.35, 0.0, 1.5708, 4.35]
