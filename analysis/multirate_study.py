"""Multirate study: how MPC rate, horizon and leg-control rate change a
1 m/s trot. Runs the grid on the sweep runner (Dask), keeps the table in
OUT/multirate.csv (re-running resumes) and writes heat maps of the velocity
tracking error and falls.

  .venv/bin/python analysis/multirate_study.py [--out out/multirate] [--workers 2] [--scheduler ADDRESS]
      [--seconds S] [--mpc-steps ...] [--horizons ...] [--leg-periods ...]
"""

import argparse
from pathlib import Path

import numpy as np

from analysis.sweep import SweepRunner, grid, heat_map

BASE = """
duration: 6.0
commands:
  - {time: 0.0, gait: trot}
  - {time: 1.0, gait: trot, vx: 1.0}
"""
# MPC steps that are multiples of every leg period below (4 ms): 83 to 10 Hz.
MPC_STEPS = [0.012, 0.02, 0.032, 0.052, 0.1]
HORIZONS = [4, 6, 10, 16]
LEG_PERIODS = [0.004, 0.002, 0.001]  # 250, 500, 1000 Hz


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/multirate")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler", help="address of a running Dask scheduler (default: a local cluster)")
    parser.add_argument("--seconds", type=float, help="simulated seconds of each point (default: BASE's 6)")
    parser.add_argument("--mpc-steps", type=float, nargs="+", default=MPC_STEPS, help="s")
    parser.add_argument("--horizons", type=int, nargs="+", default=HORIZONS)
    parser.add_argument("--leg-periods", type=float, nargs="+", default=LEG_PERIODS, help="s")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = out / "base.yaml"
    base.write_text(BASE if args.seconds is None else BASE.replace("duration: 6.0", f"duration: {args.seconds}"))
    points = grid(
        controller__mpc__step=args.mpc_steps,
        controller__mpc__horizon=args.horizons,
        controller__leg_control_period=args.leg_periods,
    )
    table = SweepRunner(base, points, out / "multirate.csv").run(scheduler=args.scheduler, workers=args.workers)
    table["mpc_rate_hz"] = np.round(1.0 / table["controller.mpc.step"]).astype(int)
    table["leg_rate_hz"] = np.round(1.0 / table["controller.leg_control_period"]).astype(int)
    table["fell"] = table["fell"].astype(float)
    for leg_rate, part in table.groupby("leg_rate_hz"):
        heat_map(
            part,
            "controller.mpc.horizon",
            "mpc_rate_hz",
            "rms_vx_error",
            out / f"rms_vx_error_leg{leg_rate}hz.png",
            f"trot at 1 m/s: rms vx error (m/s), leg control {leg_rate} Hz",
        )
        heat_map(part, "controller.mpc.horizon", "mpc_rate_hz", "fell", out / f"fell_leg{leg_rate}hz.png")
    print(f"\n{len(table)} points; rms vx error (m/s, F = fell) by MPC rate (rows) and horizon (columns):")
    for leg_rate, part in table.groupby("leg_rate_hz"):
        print(f"\n  leg control {leg_rate} Hz")
        print("    rate " + "".join(f"{k:>8}" for k in args.horizons))
        for rate in sorted(part["mpc_rate_hz"].unique()):
            cells = []
            for k in args.horizons:
                row = part[(part["mpc_rate_hz"] == rate) & (part["controller.mpc.horizon"] == k)]
                if row.empty:
                    cells.append(f"{'-':>8}")
                elif row["fell"].iloc[0]:
                    cells.append(f"{'F':>8}")
                else:
                    cells.append(f"{row['rms_vx_error'].iloc[0]:8.3f}")
            print(f"    {rate:4d} " + "".join(cells))
    print(f"\nwrote {out}/multirate.csv and heat maps")


if __name__ == "__main__":
    main()
