"""dvf-rt view: a 3D animation of a run (GIF): a daemon's log, or the built-in scenario run
in-process. Exit codes: 0 written, 1 the run cannot be shown, 2 bad arguments."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .common import as_typed, in_user_terms
from .scenario_options import add_scenario_options, scenario_from


def add_parser(sub) -> None:
    p = sub.add_parser("view", help="a 3D animation (GIF) of a daemon log or a simulated run")
    p.add_argument("log", nargs="?", help="a daemon's LCM log (default: simulate the scenario)")
    p.add_argument("--gif", default="out/dvf_view.gif", help="the animation to write")
    p.add_argument("--fps", type=float, default=15.0, help="frames per second of the GIF")
    p.add_argument("--speed", type=float, default=1.0, help="x real time")
    p.add_argument("--trail", type=float, default=1.0, help="the tool's path shown [s]")
    add_scenario_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..view import frames_from_log, frames_from_sim, view

    if not (args.fps > 0 and args.speed > 0 and args.trail >= 0):
        print(
            f"dvf-rt view: --fps {args.fps} --speed {args.speed} --trail {args.trail}: "
            "expected fps > 0, speed > 0, trail >= 0",
            file=sys.stderr,
        )
        return 2
    try:
        if args.log:
            from ..runlog import load_run

            if not Path(args.log).exists():
                print(f"dvf-rt view: {args.log}: no such file", file=sys.stderr)
                return 2
            frames = frames_from_log(load_run(Path(args.log)))
        else:
            try:
                s = scenario_from(args)
                run = s.run()
            except ValueError as err:
                print(f"dvf-rt view: {in_user_terms(str(err), as_typed(args))}", file=sys.stderr)
                return 2
            frames = frames_from_sim(run, s)
        n = view(frames, Path(args.gif), fps=args.fps, speed=args.speed, trail=args.trail)
    except ValueError as err:
        print(f"dvf-rt view: {err}", file=sys.stderr)
        return 1
    print(f"dvf-rt view: wrote {args.gif} ({n} frames)")
    return 0
