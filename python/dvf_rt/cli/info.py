"""dvf-rt info: versions, the built-in scenario and an LCM self-test."""

from __future__ import annotations

import argparse
import platform

from .. import core
from ..lcm_io import DEFAULT_URL, lcm_versions, loopback_selftest


def add_parser(sub) -> None:
    p = sub.add_parser("info", help=run.__doc__)
    p.add_argument("--lcm-url", default=DEFAULT_URL, help="LCM provider URL for the self-test")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Versions, built-in configuration and an LCM loopback self-test."""
    from ..config import DEFAULT_SCENARIO

    print("dvf_rt", core.__version__)
    for key, value in sorted(core.build_info().items()):
        print(f"  {key:10s} {value}")
    for key, value in lcm_versions().items():
        print(f"  {key:10s} {value}")
    print(f"  {'python':10s} {platform.python_version()}")
    print("built-in scenario:")
    for name, value, unit in DEFAULT_SCENARIO.describe():
        print(f"  {name:16s} {value!s:18s} {f'[{unit}]' if unit else ''}")
    print(f"LCM loopback self-test on {args.lcm_url} ...", flush=True)
    try:
        result = loopback_selftest(args.lcm_url)
    except RuntimeError as err:
        print(f"  FAILED: {err}")
        return 1
    print(
        f"  ok: {int(result['round_trips'])} round trips Python -> C++ -> Python, "
        f"worst {result['worst_latency_s'] * 1e3:.2f} ms"
    )
    return 0
