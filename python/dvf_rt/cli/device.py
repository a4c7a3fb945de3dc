"""dvf-rt device: the virtual PHANToM Omni at 1 kHz, publishing joint_state_t as a driver for
a real Omni would (docs/device.md, the device contract)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from .. import core
from ..calibration.excitation import HARMONICS, PERIOD, SWING
from ..channels import DEVICE_COMMAND_CHANNEL, JOINT_STATE_CHANNEL
from ..config import DEVICE_MOMENT
from .common import add_peer_options, as_typed, check_peer_timing, in_user_terms, ready, start_peer


def add_parser(sub) -> None:
    p = sub.add_parser("device", help=run.__doc__)
    hand, unit_defaults = core.WrenchProfile.DEFAULTS, core.VirtualDevice.DEFAULTS
    p.add_argument("--wrench", default=None, choices=core.WrenchProfile.KINDS)
    p.add_argument("--intensity", default=hand["intensity"], choices=core.WrenchProfile.INTENSITIES)
    p.add_argument(
        "--axis",
        type=float,
        nargs=3,
        default=hand["axis"],
        metavar="X",
        help="force direction or pivot axis, device base axes",
    )
    p.add_argument("--frequency", type=float, default=hand["frequency"], help="of the hand [Hz]")
    p.add_argument("--force", type=float, default=hand["force"], help="medium force amplitude [N]")
    p.add_argument(
        "--moment", type=float, default=DEVICE_MOMENT, help="medium moment amplitude [N m]"
    )
    p.add_argument("--seed", type=int, default=0, help="noise hand and encoder noise seed")
    p.add_argument(
        "--rate", type=float, default=unit_defaults["rate"], help="joint samples per second [Hz]"
    )
    p.add_argument("--duration", type=float, default=0.0, help="stop after [s], 0: at a signal")
    p.add_argument("--urdf", default=None, help="this unit's model (default: the shipped Omni)")
    unit = p.add_argument_group("the unit (where it differs from its model, as a real one does)")
    unit.add_argument(
        "--compensation",
        default=unit_defaults["compensation"],
        choices=("own", "nominal", "none"),
        help="the driver's gravity compensation: the unit's own, the nominal model's, none",
    )
    unit.add_argument(
        "--nominal-urdf",
        default=None,
        help="the model the driver knows (default: the shipped Omni): its gravity for "
        "--compensation nominal, its dynamics for the excitation's feed-forward",
    )
    for key, what in [
        ("compensation_scale", "nominal compensation times [-]"),
        ("stribeck", "static friction excess [-]"),
        ("ripple", "position ripple of friction [-]"),
        ("quantization", "encoder step [rad]"),
        ("noise", "encoder noise, 1 sigma [rad]"),
    ]:
        flag = "--" + key.replace("_", "-")
        unit.add_argument(flag, type=float, default=unit_defaults[key], help=what)
    ex = p.add_argument_group("calibration (dvf-rt calibrate)")
    ex.add_argument(
        "--excite",
        action="store_true",
        help="the motors track a periodic excitation (hand off) and publish each torque as "
        "device_command_t on --command-channel",
    )
    ex.add_argument("--period", type=float, default=PERIOD, help="of the excitation [s]")
    ex.add_argument("--harmonics", type=int, default=HARMONICS, help="of the excitation [-]")
    ex.add_argument(
        "--swing", type=float, default=SWING, help="of each actuated joint's half range [-]"
    )
    ex.add_argument("--excite-seed", type=int, default=0, help="the excitation's draw")
    p.add_argument(
        "--command-channel",
        default=DEVICE_COMMAND_CHANNEL,
        help="device_command_t: motor torques (obeyed while fresh; published with --excite)",
    )
    add_peer_options(p, JOINT_STATE_CHANNEL, "driver", role="device")
    p.set_defaults(func=run)


def profile_from(args: argparse.Namespace):
    """The hand the options describe; ValueError ("Where: field ...") for a value out of
    range, checked before anything starts (`dvf-rt up` checks its [peers.device] table so)."""
    if args.wrench is None:
        args.wrench = "none" if args.excite else core.WrenchProfile.DEFAULTS["kind"]
    check_peer_timing(args)
    for key in ("urdf", "nominal_urdf"):
        if getattr(args, key) is not None and not Path(getattr(args, key)).is_file():
            raise ValueError(f"device: {key} must be a URDF file (not found)")
    for key, low in (("compensation_scale", None), ("stribeck", 0), ("ripple", 0),
                     ("quantization", 0), ("noise", 0)):  # fmt: skip
        v = getattr(args, key)
        if not math.isfinite(v) or (low is not None and v < low):
            raise ValueError(f"device: {key} must be finite" + ("" if low is None else " and >= 0"))
    if not 0.0 < args.swing < 1.0:
        raise ValueError("device: swing must be in (0, 1) [-]")
    if not (math.isfinite(args.period) and args.period > 0.0):
        raise ValueError("device: period must be finite and > 0 [s]")
    if args.harmonics < 1:
        raise ValueError("device: harmonics must be >= 1")
    if args.excite and args.wrench != "none":
        raise ValueError("device: wrench must be none with --excite (calibrate with the hand off)")
    if args.excite and abs(args.period * args.rate - round(args.period * args.rate)) > 1e-9:
        raise ValueError("device: period must be a whole number of samples at --rate")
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
    excite = None
    if args.excite:
        from ..calibration.excitation import design
        from ..config import DEVICE_START
        from ..device import DEFAULT_URDF

        try:
            excite = design(
                args.nominal_urdf or DEFAULT_URDF,
                DEVICE_START,
                args.period,
                args.harmonics,
                args.swing,
                seed=args.excite_seed,
            )
        except ValueError as err:  # no draw within the limits at this swing
            print(f"dvf-rt device: --swing {args.swing:g}: {err}", file=sys.stderr)
            return 2
    unit = {
        "compensation": args.compensation,
        "nominal": args.nominal_urdf if args.compensation == "nominal" else None,
        "compensation_scale": args.compensation_scale,
        "stribeck": args.stribeck,
        "ripple": args.ripple,
        "quantization": args.quantization,
        "noise": args.noise,
    }
    if args.compensation == "nominal" and unit["nominal"] is None:
        from ..device import DEFAULT_URDF

        unit["nominal"] = str(DEFAULT_URDF)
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
        unit=unit,
        excite=excite,
        nominal_urdf=args.nominal_urdf,
        command_channel=args.command_channel,
    )
    print(f"dvf-rt device: sent {sent} joint samples", flush=True)
    return 0
