"""Command-line options for every field of the built-in scenario, and the scenario they set."""

from __future__ import annotations

import argparse
import math
from dataclasses import fields

from ..config import Scenario
from .common import as_typed

# --settle's default when --duration is shorter than twice the scenario's settle [-]
SHORT_RUN_SETTLE = 0.5


def add_scenario_options(parser: argparse.ArgumentParser) -> None:
    """One option per field of the scenario, with its default."""
    for f in fields(Scenario):
        default = getattr(Scenario(), f.name)
        name = option(f.name)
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
        elif f.name == "settle":  # the default follows --duration
            parser.add_argument(
                name,
                dest=f.name,
                type=float,
                default=None,
                help=f"{help}, or half of --duration when that is shorter than {2 * default:g}",
            )
        else:
            parser.add_argument(name, dest=f.name, type=type(default), default=default, help=help)


def option(field: str) -> str:
    return "--" + field.replace("_", "-")


def scenario_from(args: argparse.Namespace) -> Scenario:
    """The scenario the options set (--settle's default resolved). ValueError for a --settle
    that does not fit the run; the core checks the rest when the scenario runs, and
    `in_user_terms(err, as_typed(args))` says its refusal with the option as typed."""
    values = {f.name: getattr(args, f.name) for f in fields(Scenario)}
    duration = values["duration"]
    valid = math.isfinite(duration) and duration > 0.0  # else the core refuses --duration
    if values["settle"] is None:
        settle = Scenario().settle
        short = valid and duration < 2.0 * settle
        values["settle"] = SHORT_RUN_SETTLE * duration if short else settle
    elif valid and not (math.isfinite(values["settle"]) and 0.0 <= values["settle"] < duration):
        said = as_typed(args)
        raise ValueError(
            f"{said['settle']}: expected a finite time >= 0 [s] and shorter than {said['duration']}"
        )
    return Scenario(**values)
