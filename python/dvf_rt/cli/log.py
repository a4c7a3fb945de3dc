"""dvf-rt log OUT: record channels to a standard LCM log, with a manifest beside it.
dvf-rt log verify LOG: say whether a log is intact, and where its damage starts.
Exit codes of verify: 0 intact and complete, 1 damaged (structure, a message that does not
decode, or a manifest that does not match), 2 bad arguments or no such file, 3 intact but
incomplete (messages missing by seq: lost before the logger)."""

from __future__ import annotations

import argparse
import json
import time

from ..channels import STATUS_CHANNEL
from .common import add_key_options, add_lcm_option, ready, start_peer

INCOMPLETE = 3  # exit code of verify: intact, but messages missing by seq


def add_parser(sub) -> None:
    p = sub.add_parser("log", help="record LCM channels to a log (or: log verify LOG)")
    p.add_argument(
        "out",
        nargs="+",
        metavar="OUT | verify LOG",
        help="the log file to write (its manifest: OUT.json), or 'verify LOG'",
    )
    p.add_argument("--duration", type=float, default=0.0, help="stop after [s], 0: at a signal")
    p.add_argument("--channels", nargs="+", default=None, help="default: every DVF_ channel")
    p.add_argument("--config", default=None, help="a configuration file to record in the manifest")
    p.add_argument("--status-channel", default=STATUS_CHANNEL, help="the daemon's heartbeat")
    p.add_argument("--force", action="store_true", help="overwrite OUT and its manifest")
    add_key_options(p, None)
    add_lcm_option(p)
    p.set_defaults(func=run)


def verify(path: str) -> int:
    import sys
    from pathlib import Path

    from ..logcheck import verify as check

    if not Path(path).exists():
        print(f"dvf-rt log verify: {path}: no such file", file=sys.stderr)
        return 2
    r = check(Path(path))
    print(f"{path}: {r['events']} intact events, {r['size']} bytes")
    if r["damage"]:
        print(
            f"  DAMAGED at byte {r['damage_offset']} (event {r['damage_event']}): "
            f"{r['damage']}; {r['size'] - r['damage_offset']} bytes after it are lost"
        )
    for number, offset, channel in r["undecodable"]:
        print(f"  event {number} at byte {offset} on {channel} does not decode")
    for problem in r["manifest"]:
        print(f"  {problem}")
    for channel, lost in r["seq_gaps"].items():
        print(f"  {channel}: {lost} messages missing by seq (lost before the logger)")
    if not r["intact"]:
        print("  NOT intact")
        return 1
    if not r["complete"]:
        print(f"  intact but INCOMPLETE: {sum(r['seq_gaps'].values())} messages missing by seq")
        return INCOMPLETE
    print("  intact")
    return 0


def run(args: argparse.Namespace) -> int:
    """Record LCM channels to a log readable by lcm-logplayer and lcm.EventLog."""
    import sys
    from pathlib import Path

    if args.out[0] == "verify":
        if len(args.out) != 2:
            print("dvf-rt log verify: expected one LOG", file=sys.stderr)
            return 2
        return verify(args.out[1])
    if len(args.out) != 1:
        print("dvf-rt log: expected one OUT file (or: verify LOG)", file=sys.stderr)
        return 2
    args.out = args.out[0]
    from ..lcm_io import with_receive_buffer
    from ..peers.logger import DVF_CHANNELS, Recorder, manifest_path

    taken = [p for p in (Path(args.out), manifest_path(Path(args.out))) if p.exists()]
    if taken and not args.force:
        print(
            f"dvf-rt log: {taken[0]} exists ({taken[0].stat().st_size} bytes); pass --force to "
            f"overwrite it, or 'dvf-rt log verify {args.out}' to check it",
            file=sys.stderr,
        )
        return 2

    lc, stop = start_peer(
        with_receive_buffer(args.lcm_url), args.status_channel, "dvf-rt log", args
    )
    config = {"lcm_url": args.lcm_url}
    if args.config:
        config["file"] = args.config
        config["text"] = Path(args.config).read_text()
    # Everything the bus carried, forged or not; only the heartbeat watch believes the key.
    raw = getattr(lc, "raw", lc)
    recorder = Recorder(raw, Path(args.out), args.channels or DVF_CHANNELS, config)
    ready("dvf-rt log")
    start = time.monotonic()
    while not stop() and (args.duration <= 0 or time.monotonic() - start < args.duration):
        try:
            lc.handle_timeout(20)
        except OSError:  # interrupted by the signal that stops us
            if not stop():
                raise
    # what is already in the socket's buffer still goes in
    try:
        while lc.handle_timeout(20) > 0:
            pass
    except OSError:
        pass
    manifest = recorder.close()
    counts = {c: e["count"] for c, e in json.loads(manifest.read_text())["channels"].items()}
    print(f"dvf-rt log: wrote {args.out} ({counts}) and {manifest.name}", flush=True)
    return 0
