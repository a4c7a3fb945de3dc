"""dvf-rt bench: the benchmark suite, each figure beside a baseline from the same run."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .common import output_problem

# The se3 rows' Python baselines: the closed forms the core implements, and scipy's general
# matrix functions as context only (no goal).
CLOSED_FORMS = "closed forms in numpy (dvf_rt.oracle.se3, Python)"
SCIPY = "context: scipy.linalg expm/logm, numpy Ad (Python)"

# Why a goal may not be met here, said in the report beside the figures.
EXPLAIN = {
    "wake": "The daemon's wake-up is measured by its real-time thread at every tick that slept "
    "(ticks run at once to catch up an overrun are marked in the log and left out, as "
    "cyclictest skips the periods it missed) while its LCM threads and a Python subscriber "
    "run on the other core; cyclictest's thread runs alone. Both are pinned to the same CPU "
    "with SCHED_FIFO 80, mlockall and /dev/cpu_dma_latency 0. The host's stalls (60-130 ms, a "
    "few every 10 s) set the max and p99.9 of both, and move p99 by tens of microseconds "
    "from one turn to the next: a ratio of p99s over 30 s turns is noise of that size.",
    "end-to-end": "The proxy state leaves once per 5 ms control period with the inputs of its "
    "5 ticks, so a joint sample waits up to a period for its message; the baseline, a C++ "
    "pong answering once per period, waits alike, so the ratio is what the daemon's own "
    "threads add (receive, the real-time tick, publish).",
    "long": "The VM's host stalls it for 60-130 ms a few times every 10 s; a tick that falls in "
    "a stall wakes that late, and one that follows it runs at once to catch up (not counted "
    "as slept). On this machine the maximum is the host's, not the daemon's.",
    "authenticated": "Verification runs in the daemon's receive thread and signing in its "
    "publishing thread, never in the real-time thread whose compute time this row reports; "
    "what moves its figures is the host's noise between turns (a stall lands in the p99 of "
    "the window it hits).",
    "sweep": "The sweep's cases are independent simulations; what does not divide over the "
    "cores is the start of the worker processes (importing numpy and the core) and the plot "
    "drawn at the end, a second or so of the whole.",
    "step": "The step keeps what the hand-written one leaves out: every term of the command "
    "for the log (V_adm, V_fb, V_ff, log e, e_p, e_r), the status flags, a general screw set "
    "and reference source behind virtual calls, and the finite-and-within-limits check of "
    "every command it hands out.",
}


def add_parser(sub) -> None:
    p = sub.add_parser("bench", help=run.__doc__)
    p.add_argument("--reps", type=int, default=25, help="repetitions of every timing row")
    p.add_argument("--calls", type=int, default=2000, help="calls per repetition")
    p.add_argument("--quick", action="store_true", help="3 repetitions of 200 calls (a smoke run)")
    p.add_argument("--system", action="store_true", help="also the daemon's latencies, sweep")
    p.add_argument("--seconds", type=float, default=10.0, help="length of each latency turn [s]")
    p.add_argument(
        "--long",
        type=float,
        default=0.0,
        help="with --system: a run of this many seconds for "
        "the long wake-up, memory and replay rows (600 for the report; 0: skip)",
    )
    p.add_argument("--no-pinocchio", action="store_true", help="skip the Pinocchio baseline")
    p.add_argument("--json", default=None, help="write every row to this JSON file")
    p.add_argument("--write", default=None, help="regenerate this markdown (docs/benchmarks.md)")
    p.set_defaults(func=run)


def _against(row: dict, base: list[float], name: str) -> dict:
    out = dict(row, baseline=name, base_ns=base)
    out["ratio"] = [
        row["ours_ns"][0] / base[0],
        row["ours_ns"][1] / base[2],
        row["ours_ns"][2] / base[1],
    ]
    return out


def timing_rows(reps: int, calls: int, pinocchio: bool, log) -> list[dict]:
    from ..bench import baselines, core

    log(f"C++ suite: {reps} repetitions of {calls} calls")
    rows = core.run_core(reps, calls)
    out: list[dict] = []
    python = baselines.python_se3(max(3, reps // 5), min(calls, 500))
    log("numpy oracle of the cycle")
    numpy = baselines.numpy_cycle(max(3, reps // 5), max(20, calls // 50))
    pin = core.with_pinocchio(reps, calls, log=log) if pinocchio else []
    for r in rows:
        if r["group"] == "se3":
            out += [p for p in pin if p["group"] == "se3" and p["name"] == r["name"]]
            out.append(_against(r, python["closed"][r["name"]], CLOSED_FORMS))
            if r["name"] in python["scipy"]:
                out.append(_against(r, python["scipy"][r["name"]], SCIPY))
        elif r["group"] == "cycle":
            out.append(
                _against(r, numpy[r["name"]], "numpy oracle of the same cycle (dvf_rt.oracle)")
            )
        else:
            out.append(r)
            out += [p for p in pin if p["group"] == r["group"] and p["name"] == r["name"]]
    return out


def system_rows(seconds: float, long: float, out_dir: Path, log) -> list[dict]:
    from ..bench import system

    rows = system.wake_rows(seconds, log=log)
    rows.append(system.e2e_row(seconds, log=log))
    rows.append(system.auth_row(seconds, log=log))
    if long > 0:
        r = system.long_run(long, out_dir, log=log)
        rows += [r["wake"], r["replay"], r["rss"]]
    rows.append(system.sweep_row(log=log))
    return rows


def notes(timing: list[dict], system: list[dict]) -> list[str]:
    from ..bench.report import goal_of, system_lines

    out = []
    for r in timing:
        goal, ok = goal_of(r)
        if ok is False and r["group"] in EXPLAIN:
            out.append(f"{r['group']}: {r['name']}: {EXPLAIN[r['group']]}")
    for line in system_lines(system):
        if "NOT met" in line[-1]:
            key = next(
                (
                    k
                    for k, said in (
                        ("long", "-minute run (dvf-rt up)"),
                        ("wake", "wake"),
                        ("end-to-end", "end-to-end"),
                        ("authenticated", "authenticated"),
                        ("sweep", "sweep"),
                    )
                    if said in line[0]
                ),
                "",
            )
            if key:
                out.append(f"{line[0]}: {EXPLAIN[key]}")
    batched = next((r for r in timing if r["group"] == "step" and "limited_fraction" in r), None)
    for r in timing:
        if r["group"] == "step" and "proxy_ns" in r and batched is not None:
            p = r["proxy_ns"]
            alone = (r["ours_ns"][0] - p) / (r["base_ns"][0] - p)
            apart = abs(alone / batched["ratio"][0] - 1.0)  # the two harnesses' relative gap
            out.append(
                f"step: the DVF step is timed two ways. In batches over 2000 states recorded from "
                f"one closed loop (the goal's row), it is {batched['ratio'][0]:.2f}x the "
                "hand-written step. In closed loops of their own (each call the loop's next "
                f"step, the proxy moved by its command), {r['ratio'][0]:.2f}x with the proxy's "
                f"step in both; that step alone takes {p:.0f} ns, and taken out of both the "
                f"ratio is {alone:.2f}x. "
                + (
                    "The two harnesses agree to within 10 %: the ratio does not come from "
                    "replaying recorded states in batches."
                    if apart <= 0.1
                    else f"The two harnesses differ by {100 * apart:.0f} %, more than 10 %: on "
                    "this run, how the step is driven changes its ratio."
                )
            )
        if r["group"] == "arm" and "task_difference" in r:
            out.append(
                f"arm: {r['name']}: at 1000 states of a smooth joint motion about the Panda's "
                "ready pose (cpp/bench/arm_trajectory.hpp: 0.05 rad at 0.7 Hz and 2 mrad at "
                "40 rad/s on every joint), the twist demanded that of the motion and the "
                "previous command the solve's own. Ours scaled the twist in "
                f"{100 * r['scaled_fraction']:.1f} % of them (the scale's level-off, "
                "`scale_cap`, holds back a twist that grows faster than the jerk limits would "
                "let a scale rise and level off); KDL's unbounded command left that tick's "
                f"joint bounds in {100 * r['baseline_out_of_bounds']:.1f} %. Where ours met the "
                "twist in full, the tool twists of the two commands agree to "
                f"{r['task_difference']:.1g} of |V|."
            )
        elif r["group"] == "arm" and "max_difference" in r:
            out.append(
                f"arm: {r['name']}: ours and KDL's agree to {r['max_difference']:.1g} (the "
                "Jacobian's entries, the tool's position [m]) at the same states."
            )
    out.append(
        "Pinocchio is the PyPI `pin` wheel (its C++ headers and libraries), compiled by dvf-rt "
        "bench on first use; without it those rows are left out."
    )
    return out


def run(args: argparse.Namespace) -> int:
    """The benchmark suite: each figure a ratio to a baseline measured in the same run."""
    from ..bench import report

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    reps, calls = (3, 200) if args.quick else (args.reps, args.calls)
    problems = [
        *([f"--reps {reps}: expected >= 1"] if reps < 1 else []),
        *([f"--calls {calls}: expected >= 100"] if calls < 100 else []),
        *filter(
            None,
            (
                output_problem(getattr(args, f), f"--{f}")
                for f in ("json", "write")
                if getattr(args, f)
            ),
        ),
    ]
    if problems:
        print(f"dvf-rt bench: {problems[0]}", file=sys.stderr)
        return 2
    if not (args.seconds >= 1.0 and args.long >= 0.0):
        print(
            f"dvf-rt bench: --seconds must be >= 1 (got {args.seconds}) and --long >= 0 "
            f"(got {args.long}) [s]",
            file=sys.stderr,
        )
        return 2
    timing = timing_rows(reps, calls, not args.no_pinocchio, log)
    system = system_rows(args.seconds, args.long, Path("out"), log) if args.system else []
    report.print_table(timing, system)
    for written in filter(None, (args.json, args.write)):
        Path(written).parent.mkdir(parents=True, exist_ok=True)
    if args.json:
        Path(args.json).write_text(json.dumps({"timing": timing, "system": system}, indent=1))
    if args.write:
        argv = " ".join(a for a in sys.argv[1:] if a != args.write)
        command = "dvf-rt " + argv.replace("--write", "--write " + args.write)
        Path(args.write).write_text(report.markdown(timing, system, command, notes(timing, system)))
        log(f"wrote {args.write}")
    return 0
