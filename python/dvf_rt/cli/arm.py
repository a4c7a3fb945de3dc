"""dvf-rt arm / disarm: ask the daemon and wait for it to confirm (or say why it refused).
Exit codes: 0 confirmed, 1 refused (the daemon answered, not as asked), 2 bad arguments,
3 LCM could not start, 4 no daemon answered.
dvf-rt enable: the console's enabling device held (ENABLE sent periodically) for --duration or
until Ctrl-C: a daemon with safety.enable_timeout arms and stays ARMED only meanwhile.
Exit codes: 0 released, 2 bad arguments, 3 LCM could not start."""

from __future__ import annotations

import argparse
import sys
import time

from ..channels import COMMAND_CHANNEL, STATUS_CHANNEL
from .common import add_key_options, add_lcm_option, open_lcm, stop_on_signals

NO_DAEMON = 4  # exit code: nothing answered on the status channel


def add_parser(sub) -> None:
    for name in ("arm", "disarm"):
        p = sub.add_parser(
            name, help=f"{name} the daemon; exit 0 once confirmed, 1 if refused, 4 if no daemon"
        )
        p.add_argument("--timeout", type=float, default=3.0, help="wait at most [s]")
        p.add_argument("--run-id", type=int, default=0, help="the daemon run (0: whichever)")
        p.add_argument("--command-channel", default=COMMAND_CHANNEL)
        p.add_argument("--status-channel", default=STATUS_CHANNEL)
        add_key_options(p, "console")
        add_lcm_option(p)
        p.set_defaults(func=run, command=name)
    p = sub.add_parser(
        "enable", help="hold the enabling device (a deadman switch) for --duration or Ctrl-C"
    )
    p.add_argument("--duration", type=float, default=0.0, help="hold [s] (0: until Ctrl-C)")
    p.add_argument("--period", type=float, default=0.05, help="ENABLE sent every [s]")
    p.add_argument("--run-id", type=int, default=0, help="the daemon run (0: whichever)")
    p.add_argument("--command-channel", default=COMMAND_CHANNEL)
    add_key_options(p, "console")
    add_lcm_option(p)
    p.set_defaults(func=enable)


def run(args: argparse.Namespace) -> int:
    from ..peers.requests import request

    lc = open_lcm(args.lcm_url, f"dvf-rt {args.command}", args, "console", args.status_channel)
    done, said, heard = request(
        lc,
        args.command,
        args.command_channel,
        args.status_channel,
        args.timeout,
        args.run_id,
        requester=f"dvf-rt {args.command}",
    )
    if done:
        print(f"dvf-rt {args.command}: done: {said}", flush=True)
        return 0
    print(f"dvf-rt {args.command}: FAILED: {said}", file=sys.stderr, flush=True)
    return 1 if heard else NO_DAEMON


def enable(args: argparse.Namespace) -> int:
    from ..peers.requests import EnablingDevice

    if not 0 <= args.duration < float("inf"):
        print(f"dvf-rt enable: --duration {args.duration}: expected >= 0 s", file=sys.stderr)
        return 2
    if not 0 < args.period < float("inf"):
        print(f"dvf-rt enable: --period {args.period}: expected > 0 s", file=sys.stderr)
        return 2
    lc = open_lcm(args.lcm_url, "dvf-rt enable", args, "console")
    stopped = stop_on_signals()
    how_long = f"for {args.duration:g} s" if args.duration else "until Ctrl-C"
    print(
        f"dvf-rt enable: held {how_long} (ENABLE every {args.period * 1e3:g} ms on "
        f"{args.command_channel})",
        flush=True,
    )
    end = time.monotonic() + args.duration if args.duration else float("inf")
    with EnablingDevice(
        lc, args.command_channel, args.run_id, args.period, "dvf-rt enable"
    ) as held:
        while not stopped() and time.monotonic() < end:
            time.sleep(0.02)
    print(f"dvf-rt enable: released after {held.sent} ENABLE messages", flush=True)
    return 0
