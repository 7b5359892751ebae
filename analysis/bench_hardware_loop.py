"""Timing of the hardware control loop in emulation: the controller diagram,
the CAN codec on python-can virtual buses, the safety supervisor and the
emulated motor controllers (backed by the MultibodyPlant), paced in real
time. For each leg-loop rate it prints the period p50 / p99 / max, the time
spent in the CAN exchange, and the fraction of periods that missed their
deadline (longer than 1.5 x the nominal period); then the emulator's own
time per tick (the motor boards and the plant, which a robot does not run on
its host) and the periods with it taken out: the host loop's estimate.

  .venv/bin/python analysis/bench_hardware_loop.py [--seconds 4] [--rates 1000 500]
"""

import argparse

from diagrams import SCENARIOS_DIR
from diagrams.hardware import build_hardware, run_hardware
from diagrams.scenario import load_scenario


def measure(rate_hz: float, seconds: float):
    """Runs stand-then-trot in emulation at `rate_hz`; returns (timing, fell)."""
    scenario = load_scenario(SCENARIOS_DIR / "hardware_trot.yaml")
    scenario.duration = seconds
    scenario.controller.leg_control_period = 1.0 / rate_hz
    run, timing = run_hardware(build_hardware(scenario, emulate=True))
    return timing, run.fell


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--rates", type=float, nargs="+", default=[1000.0, 500.0])
    args = parser.parse_args()
    print(
        f"{'rate':>6} {'p50':>8} {'p99':>8} {'max':>8} {'exchange p50':>13} {'missed':>8} | "
        f"{'emulator p50':>12} {'host p50':>9} {'host p99':>9} {'host missed':>11}  (periods in ms)"
    )
    for rate in args.rates:
        timing, fell = measure(rate, args.seconds)
        ticks = max(timing.ticks, 1)
        print(
            f"{rate:6.0f} {timing.period_p50 * 1e3:8.2f} {timing.period_p99 * 1e3:8.2f} {timing.period_max * 1e3:8.2f} "
            f"{timing.exchange_p50 * 1e3:13.2f} {timing.missed_deadlines / ticks:8.1%} | "
            f"{timing.emulator_p50 * 1e3:12.2f} {timing.host_period_p50 * 1e3:9.2f} "
            f"{timing.host_period_p99 * 1e3:9.2f} {timing.host_missed_deadlines / ticks:11.1%}  "
            f"nominal {1e3 / rate:.2f} ms, {timing.ticks} ticks{', FELL' if fell else ''}"
        )


if __name__ == "__main__":
    main()
