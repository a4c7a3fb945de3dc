"""dvf-rt calibrate: the device's dynamics identified from a log of dvf-rt device --excite (or
any driver publishing the contract's device_command_t), written as a URDF dvf-rtd reads
(device.urdf). Exit codes: 0 written, 2 bad arguments, 3 refused (the
log does not determine the dynamics: too little swing, too few parameters identified)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ..calibration.excitation import PERIOD
from ..calibration.identify import BANDWIDTH, SPREAD
from ..calibration.log import DEVICE_RATE
from ..channels import DEVICE_COMMAND_CHANNEL, JOINT_STATE_CHANNEL

EXIT_REFUSED = 3  # the log cannot calibrate the device (the message says why)


def add_parser(sub) -> None:
    p = sub.add_parser("calibrate", help=run.__doc__, description=__doc__)
    p.add_argument("log", help="an LCM log of the excitation")
    p.add_argument("--out", required=True, help="the calibrated model, DEVICE.urdf")
    p.add_argument("--urdf", default=None, help="the nominal model (default: the shipped Omni)")
    p.add_argument("--period", type=float, default=PERIOD, help="of the excitation [s]")
    p.add_argument("--rate", type=float, default=DEVICE_RATE, help="the device's sample rate [Hz]")
    p.add_argument(
        "--bandwidth",
        type=float,
        default=BANDWIDTH,
        help="harmonics kept up to this frequency [Hz]",
    )
    p.add_argument(
        "--spread",
        type=float,
        default=SPREAD,
        help="how far a unit may be from the nominal model (the prior, one sigma) [-]",
    )
    p.add_argument("--validate", default=None, help="a held-out excitation log, scored")
    p.add_argument("--json", default=None, help="write the report here too")
    p.add_argument("--joint-channel", default=JOINT_STATE_CHANNEL)
    p.add_argument("--command-channel", default=DEVICE_COMMAND_CHANNEL)
    p.set_defaults(func=run)


def _check(args) -> str | None:
    from .common import output_problem

    for key in ("period", "rate", "bandwidth", "spread"):
        v = getattr(args, key)
        if not (math.isfinite(v) and v > 0):
            return f"--{key} {v:g}: must be finite and > 0"
    if args.bandwidth * args.period < 1:
        return f"--bandwidth {args.bandwidth:g}: keeps no harmonic of a {args.period:g} s period"
    for flag, path in (("log", args.log), ("--validate", args.validate), ("--urdf", args.urdf)):
        if path is not None and not Path(path).is_file():
            return f"{flag} {path}: no such file"
    if Path(args.out).suffix != ".urdf":
        return f"--out {args.out}: expected a .urdf file (what dvf-rtd's device.urdf reads)"
    return output_problem(args.out, "--out") or (
        output_problem(args.json, "--json") if args.json else None
    )


def report_lines(cal, validation=None) -> list[str]:
    lo, hi = cal.interval()
    rows = [f"  {'base parameter':30s} {'nominal':>11s} {'calibrated':>11s} {'95 % interval':>25s}"]
    for j, name in enumerate(cal.base.names):
        if cal.identified[j]:
            rows.append(
                f"  {name:30s} {cal.beta_nominal[j]:11.4e} {cal.beta[j]:11.4e} "
                f"[{lo[j]:11.4e}, {hi[j]:11.4e}]"
            )
    kept = int((~cal.identified).sum())
    lines = [
        f"{cal.periods} periods averaged (period-to-period difference "
        f"{100 * cal.repeatability:.2f} % of the swing), {cal.rows} samples per joint",
        f"identified {int(cal.identified.sum())} of {len(cal.beta)} base parameters "
        f"(condition number {cal.condition:.3g}); {kept} not excited, kept near nominal",
        *rows,
        "fit residual per actuated joint: "
        + ", ".join(
            f"{r * 1e3:.3g} mN m ({100 * r / t:.2g} % of its torque)"
            for r, t in zip(cal.residual, cal.torque_rms)
        ),
    ]
    if validation is not None:
        lines.append(
            "held-out log, torque error per actuated joint, calibrated vs nominal: "
            + ", ".join(
                f"{100 * c / t:.2g} % vs {100 * n / t:.2g} %"
                for c, n, t in zip(
                    validation["calibrated"], validation["nominal"], validation["torque_rms"]
                )  # fmt: skip
            )
        )
    return lines


def calibrate(args):
    """The calibration and its held-out scores (None without --validate); raises Refused."""
    from ..calibration.excitation import joint_limits
    from ..calibration.identify import average_periods, fit, predict
    from ..calibration.log import read_excitation
    from ..device import DEFAULT_URDF
    from ..oracle.device import chain

    nominal_path = args.urdf or DEFAULT_URDF
    links, limits = chain(nominal_path), joint_limits(nominal_path)

    def period_of(path):
        t, q, tau = read_excitation(
            path, args.rate, joint_channel=args.joint_channel, command_channel=args.command_channel
        )
        return average_periods(t, q, tau, args.period)

    cal = fit(period_of(args.log), links, limits, bandwidth=args.bandwidth, spread=args.spread)
    validation = None
    if args.validate:
        held = period_of(args.validate)
        c, t = predict(cal.theta, held, links, limits, args.bandwidth)
        n, _ = predict(cal.nominal, held, links, limits, args.bandwidth)
        validation = {"calibrated": c, "nominal": n, "torque_rms": t}
    return cal, validation, nominal_path, links


def run(args: argparse.Namespace) -> int:
    """Identify the device's dynamics from an excitation log; write DEVICE.urdf."""
    from ..calibration.identify import Refused
    from ..calibration.regressor import links_from
    from ..calibration.urdf import write_urdf

    problem = _check(args)
    if problem:
        print(f"dvf-rt calibrate: {problem}", file=sys.stderr)
        return 2
    try:
        cal, validation, nominal_path, links = calibrate(args)
    except Refused as err:
        print(f"dvf-rt calibrate: {args.log}: refused: {err}", file=sys.stderr)
        return EXIT_REFUSED
    lines = report_lines(cal, validation)
    note = (
        f"calibrated by dvf-rt calibrate from {Path(args.log).name} on {Path(nominal_path).name}: "
        f"{int(cal.identified.sum())} of {len(cal.beta)} base parameters identified"
    )
    write_urdf(nominal_path, links_from(cal.theta, links), args.out, note)
    print("\n".join(lines))
    for warning in cal.warnings:
        print(f"warning: {warning}")
    print(f"wrote {args.out}: dvf-rtd --set 'device.urdf=\"{args.out}\"' uses it")
    if args.json:
        lo, hi = cal.interval()
        report = {
            "log": str(args.log),
            "periods": cal.periods,
            "condition": cal.condition,
            "residual [N m]": cal.residual.tolist(),
            "not_excited": cal.notes,
            "warnings": cal.warnings,
            "base_parameters": [
                {
                    "name": name,
                    "nominal": float(cal.beta_nominal[j]),
                    "value": float(cal.beta[j]),
                    "stderr": float(cal.stderr[j]),
                    "interval95": [float(lo[j]), float(hi[j])],
                    "identified": bool(cal.identified[j]),
                }
                for j, name in enumerate(cal.base.names)
            ],
        }
        if validation is not None:
            report["validation [N m]"] = {k: v.tolist() for k, v in validation.items()}
        Path(args.json).write_text(json.dumps(report, indent=1) + "\n")
    return 0
