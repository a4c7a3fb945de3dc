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


def run_cases(fn, cases: list, jobs: int | None = None, label: str = "") -> list:
    """fn(case) for every case, in parallel (jobs processes, default all cores), in order."""
    jobs = jobs or os.cpu_count() or 1
    tty = sys.stderr.isatty()
    results = []
    with ProcessPoolExecutor(max_workers=jobs) as pool:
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
