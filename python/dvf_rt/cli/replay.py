"""dvf-rt replay: a daemon's log fed back through the bound C++ core, compared with what the
daemon published; or, with --publish, re-published over LCM like lcm-logplayer.
Exit codes: 0 reproduced within --tolerance (or published), 1 differences beyond it or a log
that cannot be replayed, 2 bad arguments, 3 the replay itself crashed (the signal named)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .common import add_lcm_option, open_lcm


def add_parser(sub) -> None:
    p = sub.add_parser("replay", help="replay a daemon log through the core; compare")
    p.add_argument("log")
    p.add_argument(
        "--tolerance",
        type=float,
        default=0.0,
        help="largest difference accepted per field (bit for bit: 0)",
    )
    p.add_argument(
        "--publish",
        action="store_true",
        help="re-publish the log's messages over LCM with their timing instead",
    )
    p.add_argument("--speed", type=float, default=1.0, help="with --publish: x real time")
    add_lcm_option(p)
    p.set_defaults(func=run)


def publish(log: Path, url: str, speed: float) -> int:
    from ..logfile import scan

    if not speed > 0:
        print(f"dvf-rt replay: --speed {speed}: expected > 0", file=sys.stderr)
        return 2
    s = scan(log)
    lc = open_lcm(url, "dvf-rt replay")
    start, first = time.monotonic(), s.events[0].utime if s.events else 0
    for e in s.events:
        due = start + (e.utime - first) * 1e-6 / speed
        if due > time.monotonic():
            time.sleep(due - time.monotonic())
        lc.publish(e.channel, e.data)
    print(
        f"dvf-rt replay: published {len(s.events)} events at {speed:g}x"
        + (f"; the log is damaged at byte {s.damage_offset}: {s.damage}" if s.damage else "")
    )
    return 0


def run(args: argparse.Namespace) -> int:
    from ..replay import ReplayCrashed, replay

    log = Path(args.log)
    if not log.exists():
        print(f"dvf-rt replay: {log}: no such file", file=sys.stderr)
        return 2
    if args.publish:
        return publish(log, args.lcm_url, args.speed)
    try:
        result = replay(log)
    except ValueError as err:
        print(f"dvf-rt replay: {err}", file=sys.stderr)
        return 1
    except ReplayCrashed as err:
        print(f"dvf-rt replay: CRASHED, nothing about the log is known: {err}", file=sys.stderr)
        return 3
    if result["damage"]:
        print(
            f"{log}: damaged at byte {result['damage_offset']} (event {result['damage_event']}): "
            f"{result['damage']}; replaying the {result['events']} events before it"
        )
    print(f"{log}: cycle settings from {result['settings_from']}")
    if result["stopped"]:
        print(f"{log}: {result['stopped']}")
    worst = max(result["max_diff"].values())
    speed = result["run_seconds"] / max(result["seconds"], 1e-9)
    whole = result["cycles"] == result["recorded_cycles"]
    print(
        f"replayed {result['cycles']} of the run's {result['recorded_cycles']} control cycles "
        f"({result['run_seconds']:.1f} s of the run in {result['seconds']:.2f} s, "
        f"{speed:.0f}x real time); largest difference per field:"
    )
    for name, d in result["max_diff"].items():
        print(f"  {name:10s} {d:.3g}")
    if worst <= args.tolerance:
        how = "bit for bit" if worst == 0 else f"within {args.tolerance:g}"
        print(
            f"reproduced {how}"
            + ("" if whole else f" over those {result['cycles']} cycles only: not the whole log")
        )
        return 0
    print(f"NOT reproduced: {worst:.3g} > tolerance {args.tolerance:g}")
    return 1
