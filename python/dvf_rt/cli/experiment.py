"""dvf-rt experiment NAME --out DIR: one of the paper's experiments on the in-process
simulator (its cases in parallel on all cores); `all` runs every one."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_parser(sub) -> None:
    from ..experiments import EXPERIMENTS

    p = sub.add_parser("experiment", help="reproduce one of the paper's experiments")
    p.add_argument("name", choices=[*EXPERIMENTS, "all"])
    p.add_argument("--out", default="out/experiments", help="directory for CSV, MD and PNG")
    p.add_argument("--short", action="store_true", help="fewer cases, shorter runs")
    p.add_argument("--jobs", type=int, default=None, help="processes (default: all cores)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..experiments import EXPERIMENTS

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    names = list(EXPERIMENTS) if args.name == "all" else [args.name]
    for name in names:
        EXPERIMENTS[name].run(out, short=args.short, jobs=args.jobs)
        print(f"dvf-rt experiment: wrote {out / name}.csv, .md and .png")
    if args.jobs is not None and args.jobs < 1:
        print("dvf-rt experiment: --jobs must be >= 1", file=sys.stderr)
        return 2
    return 0
