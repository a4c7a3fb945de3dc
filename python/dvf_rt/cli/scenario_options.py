"""Command-line options for every field of the built-in scenario."""

from __future__ import annotations

import argparse
from dataclasses import fields

from ..config import Scenario


def add_scenario_options(parser: argparse.ArgumentParser) -> None:
    """One option per field of the scenario, with its default."""
    for f in fields(Scenario):
        default = getattr(Scenario(), f.name)
        name = "--" + f.name.replace("_", "-")
        unit = f" [{f.metadata['unit']}]" if f.metadata["unit"] else ""
        help = f"{f.metadata['doc']}{unit}; default {default}"
        if isinstance(default, tuple):
            parser.add_argument(
                name,
                dest=f.name,
                type=float,
                nargs=len(default),
                default=default,
                metavar="X",
                help=help,
            )
        else:
            parser.add_argument(name, dest=f.name, type=type(default), default=default, help=help)
