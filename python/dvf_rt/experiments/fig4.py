"""Fig. 4: convergence from the calibration (inkwell) pose onto the beating sphere for several
k_p, no manual force (5 rad/s, R-T ratio 1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .runner import (
    describe,
    markdown_table,
    outcome,
    paper_scenario,
    run_cases,
    settling_time,
    write_csv,
)

GAINS = (2.0, 5.0, 10.0, 20.0)
BAND = 0.05e-3  # [m]


def case(args):

    kp, duration = args
    _, run = outcome(paper_scenario(k_p=kp, wrench="none", duration=duration))
    return [kp, settling_time(run, BAND), float(run["e_p"][-1]) * 1e3], (
        run["t"],
        run["e_p"],
        run["e_r"],
    )


VIA_DAEMON = True


def run(out: Path, short: bool = False, jobs: int | None = None, via_daemon=False) -> list:
    cases = [(k, 2.0 if short else 4.0) for k in GAINS]
    results = run_cases(case, cases, jobs, "fig4", via_daemon)
    rows = [r for r, _ in results]
    header = ["kp", "settling_s", "final_e_p_mm"]
    write_csv(out / "fig4.csv", header, rows)
    fmt = [[f"{r[0]:g}", f"{r[1]:.3f}", f"{r[2]:.2e}"] for r in rows]
    (out / "fig4.md").write_text(
        "# Fig. 4: convergence onto the deforming sphere\n\n"
        + describe(__doc__)
        + f"\nSettled: e_p within {BAND * 1e3:g} mm for good.\n\n"
        + markdown_table(["k_p [1/s]", "settling [s]", "final e_p [mm]"], fmt)
        + "\n\nAs in the paper, k_p sets the speed of convergence (eq. 24: e^(-k_p t) for the "
        "translation); the paper shows curves only.\n\n![fig4](fig4.png)\n"
    )
    from ..plot import pyplot, save_figure

    plt = pyplot()

    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for row, (t, e_p, e_r) in results:
        axes[0].semilogy(t, np.maximum(e_p * 1e3, 1e-9), label=f"k_p {row[0]:g}")
        axes[1].plot(t, e_r)
    axes[0].set_ylabel("e_p [mm]")
    axes[1].set_ylabel("e_r [rad]")
    axes[1].set_xlabel("t [s]")
    axes[0].legend(fontsize=8)
    save_figure(fig, out / "fig4.png")
    return rows
