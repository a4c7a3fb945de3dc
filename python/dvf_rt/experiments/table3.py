"""Table 3: the R-T ratio 4, 3, 2, 1, 0.5 at 40 rad/s, k_p 20 (c_r 0.1, c_p 100 mm/s per N):
tracking error and settling time from the inkwell start."""

from __future__ import annotations

from pathlib import Path

from .runner import (
    WHY_DIFFERENT,
    describe,
    markdown_table,
    outcome,
    paper_scenario,
    run_cases,
    settling_time,
    write_csv,
)

PAPER = {
    4.0: (0.5347, 0.1),
    3.0: (0.5996, 0.2),
    2.0: (0.6487, 0.35),
    1.0: (0.6610, 0.6),
    0.5: (0.6569, 1.3),
}
BAND = 0.05e-3  # [m] settled: e_p within 0.05 mm for good
COUPLING = (
    "The paper's trend (error and settling time falling as the R-T ratio grows) is barely "
    "there: the settling time falls by a few hundredths of a second and the error not at all. "
    "Eq. 27 says why: for a small rotation A(psi)^-T is close to I, so "
    "q' = -k_p k_r q - k_p (1 - k_r) A^-T q is close to -k_p q whatever k_r is. The translation "
    "converges at k_p alone and only the rotation at k_p k_r; the paper's start (an inkwell pose "
    "with a large tilt, turned by a person's hand) and its test bed's delays are where the "
    "coupling shows."
)


def case(args):

    kr, duration = args
    s = paper_scenario(
        w=40.0, k_p=20.0, k_r=kr, c_r=0.1, c_p=0.1, feedforward="dft", duration=duration
    )
    m, run = outcome(s)
    return [kr, m["TTE"] * 1e3, settling_time(run, BAND)]


VIA_DAEMON = True


def run(out: Path, short: bool = False, jobs: int | None = None, via_daemon=False) -> list:
    ratios = [4.0, 3.0, 2.0, 1.0, 0.5]
    cases = [(k, 3.0 if short else 6.0) for k in ratios]
    rows = run_cases(case, cases, jobs, "table3", via_daemon)
    header = ["rt_ratio", "tte_mm", "settling_s"]
    write_csv(out / "table3.csv", header, rows)
    fmt = [
        [f"{r[0]:g}", f"{r[1]:.4f}", f"{PAPER[r[0]][0]:.4f}", f"{r[2]:.3f}", f"{PAPER[r[0]][1]:g}"]
        for r in rows
    ]
    (out / "table3.md").write_text(
        "# Table 3: impact of the R-T ratio on the dynamic tracking error\n\n"
        + describe(__doc__)
        + f"\nSettled: e_p within {BAND * 1e3:g} mm for good.\n\n"
        + markdown_table(
            ["R-T ratio", "TTE [mm]", "paper TTE [mm]", "settling [s]", "paper settling [s]"], fmt
        )
        + "\n\n"
        + COUPLING
        + "\n\n"
        + WHY_DIFFERENT
        + "\n\n![table3](table3.png)\n"
    )
    from ..plot import pyplot, save_figure

    plt = pyplot()

    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot([r[0] for r in rows], [r[2] for r in rows], "o-", label="ours")
    ax.plot(list(PAPER), [v[1] for v in PAPER.values()], "s--", label="paper")
    ax.set_xlabel("R-T ratio k_r")
    ax.set_ylabel("settling time [s]")
    ax.legend()
    save_figure(fig, out / "table3.png")
    return rows
