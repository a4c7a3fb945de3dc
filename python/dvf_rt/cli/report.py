"""dvf-rt report LOG: the metrics of a daemon run (eqs. 30-32, Table 5), its settling time and
HOLD episodes, and a PNG. Exit codes: 0 done, 1 a log with nothing to report, 2 bad arguments."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ..codes import ARMED


def add_parser(sub) -> None:
    p = sub.add_parser("report", help="metrics, Table 5 and a PNG of a daemon run's log")
    p.add_argument("log")
    p.add_argument("--settle", type=float, default=1.0, help="left out after arming [s]")
    p.add_argument("--png", default=None, help="default: LOG with .report.png")
    p.set_defaults(func=run)


def settling_time(run: dict, band: float) -> float:
    """Seconds from the first arming until e_p enters `band` [m] and stays there while armed."""
    armed = np.flatnonzero(run["safety"] == ARMED)
    if len(armed) == 0:
        return float("nan")
    from ..metrics import last_outside_band

    k0 = armed[0]
    k = k0 + 1 + last_outside_band(run["e_p"][k0:], band, run["safety"][k0:] == ARMED)
    return float(run["t"][min(k, len(run["t"]) - 1)] - run["t"][k0])


def run(args: argparse.Namespace) -> int:
    from ..metrics import correlation_table
    from ..plot import angle_label, length_label, plot_report
    from ..runlog import load_run, run_summary

    log = Path(args.log)
    if not log.exists():
        print(f"dvf-rt report: {log}: no such file", file=sys.stderr)
        return 2
    try:
        run = load_run(log)
    except ValueError as err:
        print(f"dvf-rt report: {err}", file=sys.stderr)
        return 1
    s = run_summary(run, settle=args.settle)
    print(
        f"{log}: {s['cycles']} control cycles, {s['armed_cycles']} armed, {s['samples']} "
        f"measured (armed for {args.settle:g} s or more)"
    )
    print(
        f"  TTE {s['TTE'] * 1e3:.4f} mm   RTE {s['RTE']:.5f} rad   RFI {s['RFI']:.4f}   "
        f"TFI {s['TFI']:.4f}"
    )
    band = max(2.0 * s["TTE"], 1e-5) if np.isfinite(s["TTE"]) else 1e-4
    settled = settling_time(run, band)
    print(f"  settling time {settled:.3f} s (e_p within {band * 1e3:.3f} mm)")
    if "hold_episodes" in s:
        print(
            f"  HOLD episodes {s['hold_episodes']}   overruns {s['overruns']}   wake-up p50 "
            f"{s['wake_p50'] * 1e6:.0f} us, p99 {s['wake_p99'] * 1e6:.0f} us"
        )
    keep = run["safety"] == ARMED
    table = None
    if keep.sum() > 10:
        table = correlation_table(run["V_adm"][keep] + run["V_fb"][keep], run["F_T"][keep])
        print("  Table 5 (Pearson, V_C^b rows against F^b columns):")
        print("        " + "".join(f"{c:>8s}" for c in ("mx", "my", "mz", "fx", "fy", "fz")))
        for name, row in zip(("wx", "wy", "wz", "vx", "vy", "vz"), table):
            print(f"    {name}  " + "".join(f"{x:8.3f}" for x in row))
    png = Path(args.png) if args.png else log.with_suffix(".report.png")
    try:
        title = (
            f"{log.name}: TTE {length_label(s['TTE'])}, RTE {angle_label(s['RTE'])}, "
            f"{s['samples']} cycles armed {args.settle:g} s or more"
        )
        print(f"  wrote {plot_report(run, table, band, settled, png, title)}")
    except ImportError:
        print("  no PNG: matplotlib is not installed")
    return 0
