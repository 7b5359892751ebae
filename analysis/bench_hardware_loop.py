"""Timing of the hardware control loop in emulation: the controller diagram,
the CAN codec on Unix-datagram buses, the safety supervisor and the
emulated motor controllers (backed by the MultibodyPlant), paced in real
time by the run loop. For each leg-loop rate it prints the host's compute
per tick (the tick's whole step, less the emulator's time: what the robot's
computer would spend) p50 / p99, the period p50 / p99 / max, the time in the
CAN exchange, the fraction of periods that missed their deadline (longer
than 1.5 x the nominal period), then the emulator's own time per tick (the
motor boards and the plant, which a robot does not run on its host) and the
periods with it taken out: the host loop's estimate.

  .venv/bin/python analysis/bench_hardware_loop.py [--seconds 4] [--rates 1000 500]
"""

import argparse

from diagrams import SCENARIOS_DIR
from diagrams.runner import build_diagram, run_diagram
from diagrams.scenario import load_scenario


def measure(rate_hz: float, seconds: float):
    """Runs stand-then-trot in emulation at `rate_hz`; returns (timing, fell)."""
    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    scenario.duration = seconds
    scenario.controller.leg_control_period = 1.0 / rate_hz
    run = run_diagram(build_diagram(scenario, hardware=True, emulate=True))
    timing = run.loop_timing
    return timing, run.fell


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--rates", type=float, nargs="+", default=[1000.0, 500.0])
    args = parser.parse_args()
    print(
        f"{'rate':>6} {'compute p50':>11} {'p99':>6} | {'period p50':>10} {'p99':>6} {'max':>6} "
        f"{'exchange':>8} {'missed':>7} | {'emulator':>8} {'host p50':>8} {'p99':>6} {'missed':>7}  (ms)"
    )
    for rate in args.rates:
        timing, fell = measure(rate, args.seconds)
        ticks = max(timing.ticks, 1)
        print(
            f"{rate:6.0f} {timing.host_compute_p50 * 1e3:11.3f} {timing.host_compute_p99 * 1e3:6.3f} | "
            f"{timing.period_p50 * 1e3:10.2f} {timing.period_p99 * 1e3:6.2f} {timing.period_max * 1e3:6.2f} "
            f"{timing.exchange_p50 * 1e3:8.2f} {timing.missed_deadlines / ticks:7.1%} | "
            f"{timing.emulator_p50 * 1e3:8.2f} {timing.host_period_p50 * 1e3:8.2f} "
            f"{timing.host_period_p99 * 1e3:6.2f} {timing.host_missed_deadlines / ticks:7.1%}  "
            f"nominal {1e3 / rate:.2f} ms, {timing.ticks} ticks{', FELL' if fell else ''}"
        )


if __name__ == "__main__":
    main()
