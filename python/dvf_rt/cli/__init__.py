"""The dvf-rt command line: one module per command."""

from __future__ import annotations

import argparse

from .. import core
from . import (
    arm,
    bench,
    configure,
    device,
    env,
    experiment,
    info,
    log,
    replay,
    report,
    sim,
    up,
    view,
)

COMMANDS = (
    info,
    sim,
    up,
    env,
    device,
    arm,
    configure,
    log,
    replay,
    report,
    view,
    experiment,
    bench,
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="dvf-rt", description=__doc__)
    parser.add_argument("--version", action="version", version=f"dvf_rt {core.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Exit codes: 0 done, 1 the command ran and failed, 2 bad arguments or configuration."""
    args = build_parser().parse_args(argv)
    return args.func(args)
