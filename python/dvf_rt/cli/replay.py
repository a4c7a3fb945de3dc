"""dvf-rt replay: a daemon's log fed back through the bound C++ core, compared with what the
daemon published; or, with --publish, re-published over LCM like lcm-logplayer.
With --keys it also checks the tag of every input the run took and every record it published.
Exit codes: 0 reproduced within --tolerance (or published), 1 differences beyond it, a tag
refused (with --keys) or a log that cannot be replayed, 2 bad arguments, 3 the replay itself
crashed (the signal named)."""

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
    p.add_argument(
        "--keys",
        default=None,
        metavar="DIR",
        help="the deployment's key folder (ROLE.key): check the tag of every input the run "
        "took and every record it published",
    )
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
    if args.keys is not None:
        from ..security import ROLES, read_key

        try:
            for role in ROLES:
                read_key(Path(args.keys) / f"{role}.key")
        except ValueError as err:
            print(f"dvf-rt replay: --keys: {err}", file=sys.stderr)
            return 2
    try:
        result = replay(log, Path(args.keys) if args.keys is not None else None)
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
    authentic = check_tags(result, args.keys)
    if worst <= args.tolerance and authentic:
        how = "bit for bit" if worst == 0 else f"within {args.tolerance:g}"
        print(
            f"reproduced {how}"
            + ("" if whole else f" over those {result['cycles']} cycles only: not the whole log")
        )
        return 0
    if worst > args.tolerance:
        print(f"NOT reproduced: {worst:.3g} > tolerance {args.tolerance:g}")
    return 1


def check_tags(result: dict, keys: str | None) -> bool:
    """Says what is known of the run's tags; false when a tag was checked and refused."""
    tags = result["tags"]
    if tags is None:
        print(
            "tags not checked: the run was authenticated (give --keys with its key folder)"
            if result["signed"]
            else "tags: none (a run on an open bus)"
        )
        return True
    if tags["refused"]:
        print(
            f"NOT authentic: {tags['refused']} of {tags['checked']} tags refused under the keys "
            f"in {keys}; the first: {tags['first_refused']}"
        )
        return False
    print(f"authentic: all {tags['checked']} tags verify under the keys in {keys}")
    return True
