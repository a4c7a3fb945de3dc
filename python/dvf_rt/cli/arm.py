"""dvf-rt arm / disarm: ask the daemon and wait for it to confirm (or say why it refused)."""

from __future__ import annotations

import argparse

from .common import add_lcm_option, open_lcm


def add_parser(sub) -> None:
    for name in ("arm", "disarm"):
        p = sub.add_parser(name, help=f"{name} the daemon; exit 0 once confirmed, 1 if refused")
        p.add_argument("--timeout", type=float, default=3.0, help="wait at most [s]")
        p.add_argument("--run-id", type=int, default=0, help="the daemon run (0: whichever)")
        p.add_argument("--command-channel", default="DVF_COMMAND")
        p.add_argument("--status-channel", default="DVF_STATUS")
        add_lcm_option(p)
        p.set_defaults(func=run, command=name)


def run(args: argparse.Namespace) -> int:
    from ..peers.requests import request

    lc = open_lcm(args.lcm_url, f"dvf-rt {args.command}")
    done, said = request(
        lc,
        args.command,
        args.command_channel,
        args.status_channel,
        args.timeout,
        args.run_id,
        requester=f"dvf-rt {args.command}",
    )
    print(f"dvf-rt {args.command}: {'done' if done else 'FAILED'}: {said}", flush=True)
    return 0 if done else 1
