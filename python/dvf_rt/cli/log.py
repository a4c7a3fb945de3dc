"""dvf-rt log: record channels to a standard LCM log, with a manifest beside it."""

from __future__ import annotations

import argparse
import json
import time

from .common import add_lcm_option, open_lcm, ready, stop_on_signals


def add_parser(sub) -> None:
    p = sub.add_parser("log", help=run.__doc__)
    p.add_argument("out", help="the log file (its manifest: OUT.json)")
    p.add_argument("--duration", type=float, default=0.0, help="stop after [s], 0: at a signal")
    p.add_argument("--channels", nargs="+", default=None, help="default: every DVF_ channel")
    p.add_argument("--config", default=None, help="a configuration file to record in the manifest")
    add_lcm_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Record LCM channels to a log readable by lcm-logplayer and lcm.EventLog."""
    from pathlib import Path

    from ..peers.logger import DVF_CHANNELS, Recorder

    lc = open_lcm(args.lcm_url, "dvf-rt log")
    stop = stop_on_signals()
    config = {"lcm_url": args.lcm_url}
    if args.config:
        config["file"] = args.config
        config["text"] = Path(args.config).read_text()
    recorder = Recorder(lc, Path(args.out), args.channels or DVF_CHANNELS, config)
    ready("dvf-rt log")
    start = time.monotonic()
    while not stop() and (args.duration <= 0 or time.monotonic() - start < args.duration):
        try:
            lc.handle_timeout(50)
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
