"""Cases of an experiment in parallel on all cores, with progress on a terminal."""

from __future__ import annotations

import csv
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

WHY_DIFFERENT = (
    "Why our numbers differ from the paper's: the operator is scripted (a 0.1 N sinusoidal drag "
    "along x through the virtual PHANToM Omni, whose inertias and friction are estimates), not "
    "a person; the device is simulated at 1 kHz with encoder steps of 1e-4 rad and the wrench "
    "estimated by eq. 29 with a 100 ms Savitzky-Golay delay; the control loop runs at 200 Hz "
    "without the test bed's Simulink and communication delays. The trends are the paper's "
    "claims; the absolute errors are far smaller because nothing here is delayed or noisy "
    "beyond what is modelled."
)


def paper_scenario(**kw):
    """A Scenario on the paper's test bed: the wrench by eq. 29 (estimator sg, as WHY_DIFFERENT
    says), whatever dvf-rt sim's and dvf-rt up's default estimator is."""
    from ..config import Scenario

    return Scenario(**{"estimator": "sg", **kw})


def describe(doc: str) -> str:
    """An experiment's docstring as the paragraph under its report's title."""
    return " ".join(doc.split()) + "\n\n"


_via_daemon = False  # set in each worker by run_cases


def _set_via_daemon(flag: bool) -> None:
    global _via_daemon
    _via_daemon = flag


def outcome(s) -> tuple[dict, dict]:
    """(summary, run) of Scenario `s`: the in-process simulator's, or, when the experiment runs
    --via-daemon, dvf-rtd's with its LCM peers (via_daemon.py). run holds t, e_p, e_r."""
    if _via_daemon:
        from . import via_daemon

        return via_daemon.run(s)
    from ..metrics import summary

    run = s.run()
    return summary(run, settle=s.settle), run


def run_cases(fn, cases: list, jobs: int | None = None, label: str = "", via_daemon=False) -> list:
    """fn(case) for every case, in parallel (jobs processes, default all cores), in order;
    with via_daemon, outcome() goes through the daemon (one case at a time unless each can
    have a network namespace of its own)."""
    from .. import netns

    jobs = jobs or os.cpu_count() or 1
    if via_daemon and not netns.available():
        jobs = 1
    tty = sys.stderr.isatty()
    results = []
    with ProcessPoolExecutor(
        max_workers=jobs, initializer=_set_via_daemon, initargs=(via_daemon,)
    ) as pool:
        for i, r in enumerate(pool.map(fn, cases), start=1):
            results.append(r)
            if tty:
                print(f"\r{label} {i}/{len(cases)}", end="", file=sys.stderr, flush=True)
    if tty:
        print(file=sys.stderr)
    return results


def write_csv(path: Path, header: list[str], rows: list[list]) -> Path:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    return path


def markdown_table(header: list[str], rows: list[list]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(x) for x in r) + " |" for r in rows]
    return "\n".join(out)


def settling_time(run: dict, band: float) -> float:
    """Seconds until e_p enters `band` [m] and stays there (NaN if it never does)."""
    from ..metrics import last_outside_band

    k = last_outside_band(run["e_p"], band)
    if k < 0:
        return 0.0
    return float(run["t"][k + 1]) if k + 1 < len(run["t"]) else float("nan")
