"""The dvf-rt command line."""

from __future__ import annotations

import argparse
import platform
import sys

from . import core
from .lcm_io import DEFAULT_URL, lcm_versions, loopback_selftest


def cmd_info(args: argparse.Namespace) -> int:
    """Versions, built-in configuration and an LCM loopback self-test."""
    from .config import DEFAULT_SCENARIO

    print("dvf_rt", core.__version__)
    for key, value in sorted(core.build_info().items()):
        print(f"  {key:10s} {value}")
    for key, value in lcm_versions().items():
        print(f"  {key:10s} {value}")
    print(f"  {'python':10s} {platform.python_version()}")
    print("built-in scenario:")
    for key, value in DEFAULT_SCENARIO.items():
        print(f"  {key:22s} {value}")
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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="dvf-rt", description=__doc__)
    parser.add_argument("--version", action="version", version=f"dvf_rt {core.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    info = sub.add_parser("info", help=cmd_info.__doc__)
    info.add_argument("--lcm-url", default=DEFAULT_URL, help="LCM provider URL for the self-test")
    info.set_defaults(func=cmd_info)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
