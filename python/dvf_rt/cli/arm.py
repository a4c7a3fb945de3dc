"""dvf-rt arm / disarm: ask the daemon and wait for it to confirm (or say why it refused).
Exit codes: 0 confirmed, 1 refused (the daemon answered, not as asked), 2 bad arguments,
3 LCM could not start, 4 no daemon answered."""

from __future__ import annotations

import argparse
import sys

from .common import add_key_options, add_lcm_option, open_lcm

NO_DAEMON = 4  # exit code: nothing answered on the status channel


def add_parser(sub) -> None:
    for name in ("arm", "disarm"):
        p = sub.add_parser(
            name, help=f"{name} the daemon; exit 0 once confirmed, 1 if refused, 4 if no daemon"
        )
        p.add_argument("--timeout", type=float, default=3.0, help="wait at most [s]")
        p.add_argument("--run-id", type=int, default=0, help="the daemon run (0: whichever)")
        p.add_argument("--command-channel", default="DVF_COMMAND")
        p.add_argument("--status-channel", default="DVF_STATUS")
        add_key_options(p, "console")
        add_lcm_option(p)
        p.set_defaults(func=run, command=name)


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
