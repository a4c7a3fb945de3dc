"""dvf-rt device: the virtual PHANToM Omni at 1 kHz, publishing joint_state_t as a driver for
a real Omni would (the README's device contract)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ..channels import JOINT_STATE_CHANNEL
from .common import add_peer_options, as_typed, check_peer_timing, in_user_terms, ready, start_peer


def add_parser(sub) -> None:
    p = sub.add_parser("device", help=run.__doc__)
    p.add_argument(
        "--wrench",
        default="sinusoid",
        choices=(
            "none",
            "constant",
            "sinusoid",
            "figure8",
            "figure8_twist",
            "circle",
            "pivot",
            "noise",
        ),
    )
    p.add_argument("--intensity", default="medium", choices=("low", "medium", "high"))
    p.add_argument(
        "--axis",
        type=float,
        nargs=3,
        default=(1.0, 0.0, 0.0),
        metavar="X",
        help="force direction or pivot axis, device base axes",
    )
    p.add_argument("--frequency", type=float, default=0.5, help="of the hand [Hz]")
    p.add_argument("--force", type=float, default=0.1, help="medium force amplitude [N]")
    p.add_argument("--moment", type=float, default=0.002, help="medium moment amplitude [N m]")
    p.add_argument("--seed", type=int, default=0, help="noise hand and encoder noise seed")
    p.add_argument("--rate", type=float, default=1000.0, help="joint samples per second [Hz]")
    p.add_argument("--duration", type=float, default=0.0, help="stop after [s], 0: at a signal")
    p.add_argument("--urdf", default=None, help="device model (default: the shipped Omni)")
    add_peer_options(p, JOINT_STATE_CHANNEL, "driver", role="device")
    p.set_defaults(func=run)


def profile_from(args: argparse.Namespace):
    """The hand the options describe; ValueError ("Where: field ...") for a value out of
    range, checked before anything starts (`dvf-rt up` checks its [peers.device] table so)."""
    from .. import core

    check_peer_timing(args)
    if args.urdf is not None and not Path(args.urdf).is_file():
        raise ValueError("device: urdf must be a URDF file (not found)")
    return core.WrenchProfile(
        args.wrench,
        args.intensity,
        np.asarray(args.axis, float),
        args.frequency,
        force=args.force,
        moment=args.moment,
        seed=args.seed,
    )


def run(args: argparse.Namespace) -> int:
    """The virtual Omni under a scripted hand, publishing its encoder readings on LCM."""
    from ..peers.device import run_device

    try:
        profile = profile_from(args)
    except ValueError as err:
        print(f"dvf-rt device: {in_user_terms(str(err), as_typed(args))}", file=sys.stderr)
        return 2
    lc, stop = start_peer(args.lcm_url, args.status_channel, "dvf-rt device", args, "device")
    ready("dvf-rt device")
    sent = run_device(
        lc,
        args.channel,
        profile,
        args.rate,
        args.duration,
        stop,
        seed=args.seed,
        urdf=args.urdf,
        pauses=[tuple(p) for p in args.pause],
    )
    print(f"dvf-rt device: sent {sent} joint samples", flush=True)
    return 0
