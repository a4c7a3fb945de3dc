"""The dvf-rt command line."""

from __future__ import annotations

import argparse
import platform
import sys

import numpy as np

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


def cmd_sim(args: argparse.Namespace) -> int:
    """Closed-loop run of the beating-heart sphere (built-in scenario); metrics and a PNG."""
    from dataclasses import fields

    from .config import Scenario
    from .metrics import summary
    from .plot import plot_run

    scenario = Scenario(**{f.name: getattr(args, f.name) for f in fields(Scenario)})
    try:
        run = scenario.run()
    except ValueError as err:
        print(f"dvf-rt sim: {err}", file=sys.stderr)
        return 2
    m = summary(run, settle=scenario.settle)
    print(
        f"sphere r0 = {scenario.r0 * 1e3:g} mm, dr = {scenario.dr * 1e3:g} mm, "
        f"w = {scenario.w:g} rad/s; {scenario.wrench} wrench ({scenario.intensity}); "
        f"feed-forward {scenario.feedforward}, k_p = {scenario.k_p:g}, k_r = {scenario.k_r:g}"
    )
    if scenario.hand == "device":
        print("  hand -> virtual PHANToM Omni -> wrench estimator (eq. 29) -> proxy")
    else:
        print("  hand -> proxy (scripted wrench applied directly)")

    def index(x, why):
        return f"{x:.4f}" if np.isfinite(x) else f"n/a ({why})"

    print(
        f"  TTE {m['TTE'] * 1e3:.4f} mm   RTE {m['RTE']:.5f} rad   "
        f"RFI {index(m['RFI'], 'no manual moment')}   TFI {index(m['TFI'], 'no manual force')}"
        f"   (after {scenario.settle:g} s)"
    )
    flags = int(np.bitwise_or.reduce(run["status"]))
    print(f"  status flags seen: {', '.join(core.status_names(flags)) or 'none'}")
    title = (
        f"w = {scenario.w:g} rad/s, ff = {scenario.feedforward}, k_p = {scenario.k_p:g}, "
        f"TTE = {m['TTE'] * 1e3:.3f} mm, RTE = {m['RTE']:.4f} rad"
    )
    try:
        print(f"  wrote {plot_run(run, args.out, title)}")
    except ImportError:
        print("  no PNG: matplotlib is not installed (pip install 'dvf-rt[plot]')")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    """Cost per call of the reference search, per curve and surface kind (C++ timing)."""
    import json
    import subprocess

    from .device import DEFAULT_URDF
    from .lcm_io import tool_path

    out = subprocess.run(
        [str(tool_path("dvf-rt-bench")), str(args.cycles), str(DEFAULT_URDF)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    rows = [json.loads(line) for line in out.splitlines()]
    header = ("kind", "method", "median", "p99", "worst", "ratio", "evals")
    print("{:32s} {:40s} {:>9s} {:>9s} {:>9s} {:>7s} {:>5s}".format(*header))
    for r in rows:
        print(
            f"{r['kind']:32s} {r['method']:40s} {r['median_ns'] / 1e3:7.2f}us "
            f"{r['p99_ns'] / 1e3:7.2f}us {r['max_ns'] / 1e3:7.1f}us "
            f"{r['ratio_to_baseline']:7.4f} {r['max_evaluations'] or '':>5}"
        )
    print("ratio: median against the baseline of the same block; worst includes host stalls;")
    print("evals: most objective evaluations of one local search (cap 64)")
    return 0


def add_scenario_options(parser: argparse.ArgumentParser) -> None:
    """One option per field of the scenario, with its default."""
    from dataclasses import fields

    from .config import Scenario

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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="dvf-rt", description=__doc__)
    parser.add_argument("--version", action="version", version=f"dvf_rt {core.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    info = sub.add_parser("info", help=cmd_info.__doc__)
    info.add_argument("--lcm-url", default=DEFAULT_URL, help="LCM provider URL for the self-test")
    info.set_defaults(func=cmd_info)
    sim = sub.add_parser("sim", help=cmd_sim.__doc__)
    add_scenario_options(sim)
    sim.add_argument("--out", default="out/dvf_sim.png", help="PNG of errors and wrench")
    sim.set_defaults(func=cmd_sim)
    bench = sub.add_parser("bench", help=cmd_bench.__doc__)
    bench.add_argument("--cycles", type=int, default=20000, help="tool poses per kind")
    bench.set_defaults(func=cmd_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
