"""dvf-rt export LOG: a run's log as tables, one file per stream (proxy_state, status,
environment, joint_state), units in the column names, as CSV or Parquet.
Exit codes: 0 written, 1 the log holds no daemon run, 2 bad arguments, a file in the way or
pandas/pyarrow missing."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

FORMATS = {"csv": ".csv", "parquet": ".parquet"}


def add_parser(sub) -> None:
    p = sub.add_parser("export", help="a run's log as CSV or Parquet tables, units in the names")
    p.add_argument("log", help="a daemon run's LCM log")
    p.add_argument("--format", choices=sorted(FORMATS), default="csv")
    p.add_argument(
        "--out", default=None, help="the folder to write (default: LOG's name + _export)"
    )
    p.add_argument("--force", action="store_true", help="overwrite tables that exist")
    p.set_defaults(func=run)


def fail(message: str, code: int = 2) -> int:
    print(f"dvf-rt export: {message}", file=sys.stderr)
    return code


def run(args: argparse.Namespace) -> int:
    from ..export import tables
    from .common import output_problem

    log = Path(args.log)
    if not log.is_file():
        return fail(f"{log}: no such file")
    out = Path(args.out) if args.out else log.with_name(log.stem + "_export")
    problem = output_problem(str(out), "--out", folder=True)
    if problem:
        return fail(problem)
    try:
        import pandas as pd

        if args.format == "parquet":
            import pyarrow  # noqa: F401  (pandas writes Parquet through it)
    except ImportError as err:
        return fail(f"{err.name} is not installed: pip install 'dvf-rt[export]'")
    try:
        found = tables(log)
    except ValueError as err:
        return fail(str(err), 1)
    paths = {name: out / f"{name}{FORMATS[args.format]}" for name in found}
    taken = [p for p in paths.values() if p.exists()]
    if taken and not args.force:
        return fail(f"{taken[0]} exists; pass --force to overwrite it")
    out.mkdir(parents=True, exist_ok=True)
    for name, columns in found.items():
        frame = pd.DataFrame(columns)
        if args.format == "csv":
            frame.to_csv(paths[name], index=False)
        else:
            frame.to_parquet(paths[name], index=False)
        print(f"{paths[name]}: {len(frame)} rows, {len(frame.columns)} columns")
    return 0
