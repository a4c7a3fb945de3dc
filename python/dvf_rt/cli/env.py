"""dvf-rt env: the deforming-environment generator, publishing environment_t."""

from __future__ import annotations

import argparse

from ..channels import ENVIRONMENT_CHANNEL
from ..config import DEFAULT_SCENARIO
from .common import add_peer_options, as_typed, check_peer_timing, in_user_terms, ready, start_peer


def add_parser(sub) -> None:
    p = sub.add_parser("env", help=run.__doc__)
    p.add_argument(
        "--kind",
        default="sphere",
        choices=("sphere", "plane", "ellipsoid", "circle", "heart"),
        help="sphere r0 + dr sin(w t); plane moving dr sin(w t) along its normal; "
        "ellipsoid with breathing semi-axes; circle: a breathing circle (a curve); heart: "
        "cardiac harmonics plus respiration (see dvf_rt.peers.environment.HeartProfile)",
    )
    sphere = DEFAULT_SCENARIO  # the paper's beating sphere, as dvf-rt sim has it
    p.add_argument("--r0", type=float, default=sphere.r0, help="mean radius [m] (sphere, heart)")
    p.add_argument(
        "--dr",
        type=float,
        default=sphere.dr,
        help="radius amplitude (sphere) or displacement amplitude (plane) [m]",
    )
    p.add_argument("--w", type=float, default=sphere.w, help="deforming frequency [rad/s]")
    p.add_argument(
        "--center",
        type=float,
        nargs=3,
        default=(0.0, 0.0, 0.0),
        metavar="X",
        help="centre [m] (sphere, ellipsoid, heart)",
    )
    p.add_argument(
        "--point",
        type=float,
        nargs=3,
        default=(0.0, 0.0, 0.015),
        metavar="X",
        help="a point of the plane [m]",
    )
    p.add_argument(
        "--normal",
        type=float,
        nargs=3,
        default=(0.0, 0.0, 1.0),
        metavar="X",
        help="the plane's normal [-]",
    )
    p.add_argument("--rate", type=float, default=500.0, help="messages per second [Hz]")
    p.add_argument("--duration", type=float, default=0.0, help="stop after [s], 0: at a signal")
    add_peer_options(p, ENVIRONMENT_CHANNEL, "generator", role="environment")
    p.set_defaults(func=run)


def profile_from(args: argparse.Namespace):
    """The motion the options describe; ValueError ("Where: field ...") for a value out of
    range, checked before anything starts (`dvf-rt up` checks its [peers.env] table so)."""
    from ..peers.environment import make_profile

    check_peer_timing(args)

    if args.kind == "sphere":
        return make_profile("sphere", center=args.center, r0=args.r0, dr=args.dr, w=args.w)
    if args.kind == "plane":
        return make_profile(
            "plane", point=args.point, normal=args.normal, amplitude=args.dr, w=args.w
        )
    if args.kind == "ellipsoid":
        return make_profile("ellipsoid", center=args.center, w=args.w)
    if args.kind == "circle":
        return make_profile(
            "circle",
            center=tuple(args.center),
            normal=tuple(args.normal),
            r0=args.r0,
            dr=args.dr,
            w=args.w,
        )
    return make_profile("heart", center=tuple(args.center), r0=args.r0)


def run(args: argparse.Namespace) -> int:
    """The deforming-environment generator: constraint states with exact derivatives on LCM."""
    import sys

    from ..peers.environment import run_generator

    try:
        profile = profile_from(args)
    except ValueError as err:
        print(f"dvf-rt env: {in_user_terms(str(err), as_typed(args))}", file=sys.stderr)
        return 2
    lc, stop = start_peer(args.lcm_url, args.status_channel, "dvf-rt env", args, "environment")
    ready("dvf-rt env")
    sent = run_generator(
        lc,
        args.channel,
        profile,
        args.rate,
        args.duration,
        stop,
        pauses=[tuple(p) for p in args.pause],
    )
    print(f"dvf-rt env: sent {sent} {args.kind} states", flush=True)
    return 0
