"""dvf-rt robot: a simulated arm behind a joint velocity interface, speaking Drake's
lcmt_panda_status / lcmt_panda_command as drake-franka-driver does (docs/robot.md)."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from .. import core
from ..channels import ARM_COMMAND_CHANNEL, ARM_STATUS_CHANNEL
from ..lcm_io import with_receive_buffer
from .common import add_peer_options, add_span_option, ready, start_peer


def add_parser(sub) -> None:
    p = sub.add_parser("robot", help=run.__doc__)
    servo = core.ArmServo.DEFAULTS
    p.add_argument(
        "--engine",
        default="kdl",
        choices=("kdl",),
        help="kdl: the arm model's own dynamics under a joint servo (sim/arm_sim.hpp)",
    )
    p.add_argument(
        "--paced",
        action="store_true",
        help="one period per tick of its own clock (default: lockstep, one per command)",
    )
    p.add_argument("--rate", type=float, default=servo["rate"], help="its period's rate [Hz]")
    p.add_argument("--bandwidth", type=float, default=servo["bandwidth"], help="servo [Hz]")
    p.add_argument("--damping-ratio", type=float, default=servo["damping_ratio"], help="servo")
    p.add_argument("--delay", type=float, default=servo["delay"], help="command to servo [s]")
    p.add_argument(
        "--filter-cutoff", type=float, default=servo["filter_cutoff"], help="[Hz], 0: none"
    )
    p.add_argument(
        "--quantization", type=float, default=servo["quantization"], help="encoders [rad]"
    )
    p.add_argument("--duration", type=float, default=0.0, help="stop after [s], 0: at a signal")
    p.add_argument(
        "--command-channel", default=ARM_COMMAND_CHANNEL, help="lcmt_panda_command: obeyed"
    )
    add_span_option(
        p,
        "--block",
        "the arm blocked at AT [s] for FOR [s]: its joints stay where they are while the "
        "commands go on (an obstacle)",
    )
    add_span_option(p, "--user-stop", "its user stop pressed at AT [s] for FOR [s], then released")
    add_peer_options(p, ARM_STATUS_CHANNEL, "driver", role="device")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """The simulated Panda (an instrument on its hand) at its ready pose, on LCM."""
    from ..arm import INSTRUMENT_X_ET, load_panda, panda_ready
    from ..peers.robot import run_robot

    if not (math.isfinite(args.duration) and args.duration >= 0.0):
        print(f"dvf-rt robot: --duration {args.duration}: expected >= 0 [s]", file=sys.stderr)
        return 2
    for flag, spans in (
        ("--pause", args.pause),
        ("--block", args.block),
        ("--user-stop", args.user_stop),
    ):
        if not all(math.isfinite(x) and x >= 0.0 for span in spans for x in span):
            print(f"dvf-rt robot: {flag}: expected AT FOR, finite times >= 0 [s]", file=sys.stderr)
            return 2
    try:
        servo = core.ArmServo(
            rate=args.rate,
            bandwidth=args.bandwidth,
            damping_ratio=args.damping_ratio,
            delay=args.delay,
            filter_cutoff=args.filter_cutoff,
            quantization=args.quantization,
        )
    except ValueError as err:
        print(f"dvf-rt robot: {err}", file=sys.stderr)
        return 2
    arm = load_panda(INSTRUMENT_X_ET)
    # room in the socket for the commands of a host stall's catch-up (see peers.robot.Commands)
    url = with_receive_buffer(args.lcm_url)
    lc, stop = start_peer(url, args.status_channel, "dvf-rt robot", args, "device")
    ready("dvf-rt robot")
    ran = run_robot(
        lc,
        args.channel,
        args.command_channel,
        arm,
        np.asarray(panda_ready()),
        servo,
        not args.paced,
        args.duration,
        stop,
        pauses=[tuple(x) for x in args.pause],
        blocks=[tuple(x) for x in args.block],
        user_stops=[tuple(x) for x in args.user_stop],
    )
    print(f"dvf-rt robot: ran {ran} periods", flush=True)
    return 0
