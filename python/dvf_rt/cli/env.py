"""dvf-rt env: the deforming-environment generator, publishing environment_t."""

from __future__ import annotations

import argparse

import numpy as np

from ..channels import (
    ECG_CHANNEL,
    ENVIRONMENT_CHANNEL,
    ENVIRONMENT_TRUTH_CHANNEL,
    OBSERVATION_CHANNEL,
)
from ..config import DEFAULT_SCENARIO
from ..tracking.imaging import MODALITIES
from .common import (
    add_peer_options,
    add_span_option,
    as_typed,
    check_peer_timing,
    in_user_terms,
    ready,
    start_peer,
)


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
    seen = p.add_argument_group(
        "imaging (--observe): the true heart seen as a modality would, for dvf-rt track"
    )
    seen.add_argument(
        "--observe",
        choices=tuple(MODALITIES),
        default=None,
        help="publish frames of the true heart (dvf_rt.tracking.heart_truth) on "
        f"{OBSERVATION_CHANNEL}, R-waves on {ECG_CHANNEL} and the truth on "
        f"{ENVIRONMENT_TRUTH_CHANNEL} instead of exact states (--kind heart only; "
        f"--duration 0 runs {OBSERVED_SPAN:.0f} s)",
    )
    seen.add_argument("--seed", type=int, default=0, help="of the truth and of the frames")
    seen.add_argument("--drop-rate", type=float, default=None, help="chance a frame is lost")
    seen.add_argument("--outlier-rate", type=float, default=None, help="chance one is displaced")
    add_span_option(seen, "--drop", "lose every frame acquired from AT [s] for FOR [s]")
    add_span_option(seen, "--outlier-burst", "displace every frame from AT [s] for FOR [s]")
    add_span_option(seen, "--ecg-pause", "send no R-wave from AT [s] for FOR [s]")
    seen.add_argument(
        "--stamp-offset",
        type=float,
        default=0.0,
        help="stamp each acquisition this late [s] (a pipeline's unknown latency)",
    )
    p.set_defaults(func=run)


OBSERVED_SPAN = 600.0  # [s] the true heart's length when --duration is 0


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


def observed_from(args: argparse.Namespace):
    """(truth, modality) of --observe; ValueError for options that do not go with it."""
    from ..tracking.heart_truth import HeartTruth
    from ..tracking.imaging import modality

    if args.kind != "heart":
        raise ValueError(f"--observe: --kind {args.kind}; expected --kind heart")
    overrides = {}
    for name in ("drop_rate", "outlier_rate"):
        value = getattr(args, name)
        if value is not None:
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"--{name.replace('_', '-')} {value}: expected 0 to 1")
            overrides[name] = value
    truth = HeartTruth(
        args.duration or OBSERVED_SPAN, seed=args.seed, center=tuple(args.center), r0=args.r0
    )
    return truth, modality(args.observe, **overrides)


def run(args: argparse.Namespace) -> int:
    """The deforming-environment generator: constraint states with exact derivatives on LCM."""
    import sys

    from ..peers.environment import run_generator

    try:
        profile = profile_from(args)
        observed = observed_from(args) if args.observe else None
    except ValueError as err:
        print(f"dvf-rt env: {in_user_terms(str(err), as_typed(args))}", file=sys.stderr)
        return 2
    lc, stop = start_peer(args.lcm_url, args.status_channel, "dvf-rt env", args, "environment")
    ready("dvf-rt env")
    if observed is not None:
        from ..peers.imaging import run_imaging

        truth, mod = observed
        sent = run_imaging(
            lc,
            {
                "observation": OBSERVATION_CHANNEL,
                "ecg": ECG_CHANNEL,
                "environment_truth": ENVIRONMENT_TRUTH_CHANNEL,
            },
            truth,
            mod,
            np.eye(4),
            stop,
            seed=args.seed,
            pauses=[tuple(p) for p in args.pause],
            outlier_bursts=[tuple(p) for p in args.outlier_burst],
            drops=[tuple(p) for p in args.drop],
            ecg_pauses=[tuple(p) for p in args.ecg_pause],
            stamp_offset=args.stamp_offset,
        )
        print(
            f"dvf-rt env: sent {sent['frames']} {mod.name} frames, {sent['r_waves']} R-waves, "
            f"{sent['truth']} true states",
            flush=True,
        )
        return 0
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
