"""dvf-rt configure: change the running daemon's controller; it applies the whole
configuration (blended without a jump) or rejects it whole and says why. Exit codes: 0
applied, 1 rejected (the daemon's reason said), 2 bad arguments, 4 no daemon answered."""

from __future__ import annotations

import argparse
import sys
import time

from ..channels import CONFIG_CHANNEL, STATUS_CHANNEL
from .arm import NO_DAEMON
from .common import add_key_options, add_lcm_option, as_typed, open_lcm

FIELDS = (
    ("k_p", "1/s"),
    ("k_r", "-"),
    ("c_r", "rad/(s N m)"),
    ("c_p", "m/(s N)"),
    ("v_max", "m/s"),
    ("w_max", "rad/s"),
    ("a_max", "m/s^2"),
    ("alpha_max", "rad/s^2"),
    ("blend_time", "s"),
)


def codes(prefix: str) -> dict[str, int]:
    """controller_config_t's PREFIX_* constants by their names in lower case ("FF_": none, dc,
    dft; "LAW_": separate, double_geodesic, logarithmic): the core's names of the modes."""
    from ..codes import constants
    from ..lcmtypes import controller_config_t

    return {name.lower(): v for name, v in constants(controller_config_t, prefix).items()}


def add_parser(sub) -> None:
    from .. import core

    defaults = core.ControllerConfig()
    p = sub.add_parser("configure", help=run.__doc__)
    for name, unit in FIELDS:
        p.add_argument(
            "--" + name.replace("_", "-"),
            dest=name,
            type=float,
            default=getattr(defaults, name),
            help=f"[{unit}]",
        )
    p.add_argument("--feedforward", default=defaults.feedforward, choices=sorted(codes("FF_")))
    p.add_argument("--law", default=defaults.law, choices=sorted(codes("LAW_")))
    p.add_argument("--timeout", type=float, default=3.0, help="wait at most [s]")
    p.add_argument("--config-channel", default=CONFIG_CHANNEL)
    p.add_argument("--status-channel", default=STATUS_CHANNEL)
    add_key_options(p, "console")
    add_lcm_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Send a whole controller configuration; exit 0 once applied, 1 if rejected (the reason,
    and the option that set the field), 4 if no daemon answers. The values are not checked
    here: the daemon is the one that decides."""
    from ..lcmtypes import controller_config_t
    from ..peers.clock import wall_utime
    from .status import decode_status

    lc = open_lcm(args.lcm_url, "dvf-rt configure", args, "console", args.status_channel)
    answers = []
    lc.subscribe(args.status_channel, lambda _c, data: answers.append(decode_status(data)))
    m = controller_config_t()
    for name, _ in FIELDS:
        setattr(m, name, getattr(args, name))
    m.feedforward = codes("FF_")[args.feedforward]
    m.law = codes("LAW_")[args.law]
    m.utime = wall_utime()
    m.seq = m.utime  # increasing across invocations: the newest by seq wins
    lc.publish(args.config_channel, m.encode())
    deadline = time.monotonic() + args.timeout
    while time.monotonic() < deadline:
        lc.handle_timeout(20)
        for st in filter(None, answers):
            result = st.config_result
            if result.startswith(f"applied seq {m.seq}"):
                print(f"dvf-rt configure: {result}", flush=True)
                return 0
            if result.startswith(f"rejected seq {m.seq}"):
                # the daemon names its field: say which option of this command set it
                field = result.partition(": ")[2].split(" ", 1)[0]
                typed = as_typed(args).get(field)
                print(f"dvf-rt configure: {result}" + (f" ({typed})" if typed else ""))
                return 1
        answers.clear()
    print(
        f"dvf-rt configure: no answer from dvf-rtd on {args.status_channel} within "
        f"{args.timeout:g} s",
        file=sys.stderr,
    )
    return NO_DAEMON
