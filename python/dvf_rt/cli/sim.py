"""dvf-rt sim: the in-process closed-loop simulator on the built-in scenario."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from .. import core
from .common import as_typed, in_user_terms, output_problem
from .scenario_options import add_scenario_options, scenario_from


def add_parser(sub) -> None:
    p = sub.add_parser("sim", help=run.__doc__)
    add_scenario_options(p)
    p.add_argument("--out", default="out/dvf_sim.png", help="PNG of errors and wrench")
    p.set_defaults(func=run)


def fail(message: str) -> int:
    print(f"dvf-rt sim: {message}", file=sys.stderr)
    return 2


def run(args: argparse.Namespace) -> int:
    """Closed-loop run of the beating-heart sphere (built-in scenario); metrics and a PNG."""
    from ..metrics import summary
    from ..plot import angle_label, length_label, plot_run

    problem = output_problem(args.out, "--out")
    if problem:
        return fail(problem)
    try:
        scenario = scenario_from(args)
        run = scenario.run()
        m = summary(run, settle=scenario.settle)
    except ValueError as err:
        return fail(in_user_terms(str(err), as_typed(args)))
    if not (math.isfinite(m["TTE"]) and math.isfinite(m["RTE"])):
        return fail("the run's errors are not finite; check the gains and the scenario")
    print(
        f"sphere r0 = {scenario.r0 * 1e3:g} mm, dr = {scenario.dr * 1e3:g} mm, "
        f"w = {scenario.w:g} rad/s; {scenario.wrench} wrench ({scenario.intensity}); "
        f"feed-forward {scenario.feedforward}, k_p = {scenario.k_p:g}, k_r = {scenario.k_r:g}"
    )
    if scenario.robot == "none":
        tool = "proxy"
    else:
        tool = (
            f"{scenario.robot}'s measured tool (simulated, lockstep; servo "
            f"{scenario.servo_bandwidth:g} Hz, {scenario.servo_delay * 1e3:g} ms)"
        )
    if scenario.hand == "device":
        estimator = "eq. 29" if scenario.estimator == "sg" else "momentum observer"
        print(f"  hand -> virtual PHANToM Omni -> wrench estimator ({estimator}) -> {tool}")
    else:
        print(f"  hand -> {tool} (scripted wrench applied directly)")
    if "reflex" in run:
        reflex = int(np.bitwise_or.reduce(run["reflex"]))
        names = [n for n, bit in core.ArmSim.REFLEXES.items() if reflex & bit]
        limited = np.mean((run["status"] & int(core.Status.JOINT_LIMITED)) != 0)
        print(
            f"  arm: reflexes {', '.join(names) or 'none'}; twist scaled to the joints' limits "
            f"on {100 * limited:.1f} % of ticks"
        )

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
        f"TTE = {length_label(m['TTE'])}, RTE = {angle_label(m['RTE'])}"
    )
    try:
        print(f"  wrote {plot_run(run, args.out, title)}")
    except ImportError:
        print("  no PNG: matplotlib is not installed (pip install 'dvf-rt[plot]')")
    return 0
