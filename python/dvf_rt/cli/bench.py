"""dvf-rt bench: cost per call of the reference search (C++ timing)."""

from __future__ import annotations

import argparse
import json
import subprocess

from ..device import DEFAULT_URDF
from ..lcm_io import tool_path


def add_parser(sub) -> None:
    p = sub.add_parser("bench", help=run.__doc__)
    p.add_argument("--cycles", type=int, default=20000, help="tool poses per kind")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Cost per call of the reference search, per curve and surface kind (C++ timing)."""
    out = subprocess.run(
        [str(tool_path("dvf-rt-bench")), str(args.cycles), str(DEFAULT_URDF)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    rows = [json.loads(line) for line in out.splitlines()]
    header = ("kind", "method", "median", "p99", "worst", "ratio", "evals")
    print("{:32s} {:40s} {:>9s} {:>9s} {:>9s} {:>7s} {:>5s}".format(*header))
    for r in rows:
        print(
            f"{r['kind']:32s} {r['method']:40s} {r['median_ns'] / 1e3:7.2f}us "
            f"{r['p99_ns'] / 1e3:7.2f}us {r['max_ns'] / 1e3:7.1f}us "
            f"{r['ratio_to_baseline']:7.4f} {r['max_evaluations'] or '':>5}"
        )
    print("ratio: median against the baseline of the same block; worst includes host stalls;")
    print("evals: most objective evaluations of one local search (cap 64)")
    return 0
