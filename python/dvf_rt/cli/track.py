"""dvf-rt track: the heart tracker, from imaging frames and R-waves to the environment at
1 kHz (docs/environment.md)."""

from __future__ import annotations

import argparse
import sys

from .. import core
from ..channels import ECG_CHANNEL, ENVIRONMENT_CHANNEL, OBSERVATION_CHANNEL
from ..tracking.tracker import TrackerConfig
from .common import add_peer_options, ready, start_peer


def add_parser(sub) -> None:
    p = sub.add_parser("track", help=run.__doc__)
    defaults = TrackerConfig()
    rate = core.RtCycle.DEFAULTS["haptic_rate"]  # the daemon's tick
    p.add_argument("--rate", type=float, default=rate, help="states published per second [Hz]")
    p.add_argument("--duration", type=float, default=0.0, help="stop after [s], 0: at a signal")
    p.add_argument("--no-ecg", action="store_true", help="ignore the ECG: phase from images")
    p.add_argument(
        "--harmonics", type=int, default=defaults.harmonics, help="cardiac harmonics modelled"
    )
    p.add_argument(
        "--jerk-limit",
        type=float,
        default=defaults.jerk_limit,
        help="largest jerk of a correction's blend-out, per sphere parameter [m/s^3]",
    )
    p.add_argument(
        "--registration",
        default=None,
        help='JSON {"X_WI": 4x4, "stamp_offset": s} from dvf_rt.tracking.calibration '
        "(default: the imaging frame is the world, stamps exact)",
    )
    p.add_argument("--observation-channel", default=OBSERVATION_CHANNEL, help="observation_t in")
    p.add_argument("--ecg-channel", default=ECG_CHANNEL, help="ecg_t in")
    add_peer_options(p, ENVIRONMENT_CHANNEL, "tracker", role="environment")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """The heart tracker: a Fourier-series Kalman filter with the ECG, forecast through the
    imaging latency, published as environment_t with its sigma and confidence."""
    from ..peers.tracker import Registration, run_tracker

    try:
        registration = Registration.read(args.registration) if args.registration else Registration()
        if not args.rate > 0 or args.harmonics < 1 or not args.jerk_limit > 0:
            raise ValueError("--rate, --harmonics and --jerk-limit: expected positive values")
        config = TrackerConfig(
            use_ecg=not args.no_ecg, harmonics=args.harmonics, jerk_limit=args.jerk_limit
        )
    except ValueError as err:
        print(f"dvf-rt track: {err}", file=sys.stderr)
        return 2
    lc, stop = start_peer(args.lcm_url, args.status_channel, "dvf-rt track", args, "environment")
    if args.key_file:  # signed frames and R-waves only: the imaging peer has this role's key
        from ..security import read_key

        key = read_key(args.key_file)
        for channel in (args.observation_channel, args.ecg_channel):
            lc.trust(channel, "environment", key)
    channels = {
        "observation": args.observation_channel,
        "ecg": args.ecg_channel,
        "environment": args.channel,
    }
    # ready (what dvf-rt up waits for) once the forecast is warm: armed before, it would hold
    out = run_tracker(
        lc,
        channels,
        config,
        registration,
        args.duration,
        stop,
        args.rate,
        on_trusted=lambda: ready("dvf-rt track"),
    )
    print(
        f"dvf-rt track: sent {out['sent']} states from {out['frames']} frames and "
        f"{out['r_waves']} R-waves ({out['gated']} frames refused by the gate, "
        f"{out['refused']} messages undecodable)",
        flush=True,
    )
    return 0
