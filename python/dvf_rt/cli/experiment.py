"""dvf-rt experiment NAME --out DIR: one of the paper's experiments on the in-process
simulator (its cases in parallel on all cores); `all` runs every one."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .common import output_problem


def add_parser(sub) -> None:
    from ..experiments import EXPERIMENTS

    p = sub.add_parser("experiment", help="reproduce one of the paper's experiments")
    p.add_argument("name", choices=[*EXPERIMENTS, "all"])
    p.add_argument(
        "--out",
        default="out/experiments",
        help="directory for CSV, MD and PNG; `all` also writes DIR.md, every report in one "
        "page (--out docs/experiments regenerates docs/experiments.md)",
    )
    p.add_argument("--short", action="store_true", help="fewer cases, shorter runs")
    p.add_argument("--jobs", type=int, default=None, help="processes (default: all cores)")
    p.add_argument(
        "--via-daemon",
        action="store_true",
        help="run each case through dvf-rtd and its LCM peers (dvf-rt up) instead of the "
        "in-process simulator, where the hand drives the device (fig4, fig5, table3, delay)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import time

    from ..experiments import EXPERIMENTS, report

    if args.jobs is not None and args.jobs < 1:
        print(f"dvf-rt experiment: --jobs {args.jobs}: expected >= 1", file=sys.stderr)
        return 2
    problem = output_problem(args.out, "--out", folder=True)
    if problem:
        print(f"dvf-rt experiment: {problem}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    names = list(EXPERIMENTS) if args.name == "all" else [args.name]
    results, seconds = {}, {}
    for name in names:
        module = EXPERIMENTS[name]
        kw = {}
        if args.via_daemon and getattr(module, "VIA_DAEMON", False):
            kw["via_daemon"] = True
        elif args.via_daemon:
            print(f"dvf-rt experiment: {name}: in-process only (the hand acts on the proxy)")
        t0 = time.monotonic()
        results[name] = module.run(out, short=args.short, jobs=args.jobs, **kw)
        seconds[name] = time.monotonic() - t0
        print(f"dvf-rt experiment: wrote {out / name}.csv, .md and .png ({seconds[name]:.1f} s)")
    if args.name == "all":
        command = "dvf-rt experiment all" + "".join(
            f" {flag}"
            for flag, on in (("--short", args.short), ("--via-daemon", args.via_daemon))
            if on
        )
        path = report.write(out.with_suffix(".md"), out, results, seconds, command)
        print(f"dvf-rt experiment: wrote {path}")
    return 0
