"""Fig. 7: the operator drives the tool along a straight line and round a circle on the
deforming sphere (5 rad/s, k_p 10, R-T ratio 1, dft): the hand decides the tangential path, the
DVF keeps the tool on the beating surface with its shaft along the normal."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .runner import describe, markdown_table, paper_scenario, run_cases, write_csv

# The line: a constant 0.05 N along world x (5 mm/s at c_p 0.1 m/(s N)) from the top of the
# sphere. The circle: 0.05 N turning at 0.25 Hz in the tangent plane, a circle of radius
# v / w = 5 mm/s / (2 pi 0.25 Hz) = 3.2 mm.
PATHS = {
    "line": dict(wrench="constant", axis=(1.0, 0.0, 0.0), force=0.05),
    "circle": dict(wrench="circle", force=0.05, frequency=0.25),
}


def case(args):
    from ..metrics import summary

    path, duration = args
    s = paper_scenario(
        w=5.0,
        k_p=10.0,
        k_r=1.0,
        start=(0.0, 0.0, 1.0),
        hand="script",
        duration=duration,
        **PATHS[path],
    )
    run = s.run()
    m = summary(run, settle=s.settle)
    k = run["t"] >= s.settle
    p = run["X_WT"][k, :3, 3]
    # The path on the sphere, free of the beat: the direction from the centre, at r0.
    n = p / np.linalg.norm(p, axis=1)[:, None]
    if path == "line":  # the hand pushes along world x: travel along the arc, spread across
        travel = s.r0 * float(np.arctan2(n[-1, 0], n[-1, 2]) - np.arctan2(n[0, 0], n[0, 2]))
        spread = s.r0 * float(np.std(np.arcsin(np.clip(n[:, 1], -1.0, 1.0))))
        size = abs(travel)
    else:  # the circle: its angular radius about the mean direction, and how much it varies
        axis = n.mean(axis=0) / np.linalg.norm(n.mean(axis=0))
        rho = s.r0 * np.arccos(np.clip(n @ axis, -1.0, 1.0))
        size, spread = float(np.mean(rho)), float(np.std(rho))
    row = [path, m["TTE"] * 1e3, m["RTE"], size * 1e3, spread * 1e3]
    return row, (p, run["X_WD"][k, :3, 3])


def run(out: Path, short: bool = False, jobs: int | None = None) -> list:
    # One whole turn of the circle after the 1 s settle, short or not (the runs are quick).
    results = run_cases(case, [(p, 5.0) for p in PATHS], jobs, "fig7")
    rows = [r for r, _ in results]
    header = ["path", "tte_mm", "rte_rad", "size_mm", "spread_mm"]
    write_csv(out / "fig7.csv", header, rows)
    (out / "fig7.md").write_text(
        "# Fig. 7: driving a line and a circle on the deforming sphere\n\n"
        + describe(__doc__)
        + "\n"
        + markdown_table(
            ["path", "TTE [mm]", "RTE [rad]", "size [mm]", "spread [mm]"],
            [[r[0], f"{r[1]:.4f}", f"{r[2]:.4f}", f"{r[3]:.1f}", f"{r[4]:.3f}"] for r in rows],
        )
        + "\n\nMeasured on the sphere's mean radius along the direction from its centre, so "
        "the beat drops out: the line's size is how far the tool travelled along the arc the "
        "hand pushed it on and its spread how far it strayed across; the circle's size is its "
        "mean radius (3.2 mm asked: 5 mm/s turning at 0.25 Hz) and its spread the radius's "
        "standard deviation. What the hand decides stays as the hand made it while the surface "
        "beats under it (the paper shows the trajectories only).\n\n![fig7](fig7.png)\n"
    )
    from ..plot import pyplot, save_figure

    plt = pyplot()
    fig = plt.figure(figsize=(11, 7))
    for col, (row, (p, p_d)) in enumerate(results):
        ax = fig.add_subplot(2, 2, col + 1, projection="3d")
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 40), np.linspace(0, 0.5 * np.pi, 12))
        r0 = 15.0
        ax.plot_wireframe(
            r0 * np.cos(u) * np.sin(v),
            r0 * np.sin(u) * np.sin(v),
            r0 * np.cos(v),
            color="0.85",
            lw=0.4,
        )
        ax.plot(*(p_d * 1e3).T, lw=0.8, color="C1", label="reference")
        ax.plot(*(p * 1e3).T, lw=1.2, color="C0", label="tool")
        ax.set_title(f"({'ab'[col]}) {row[0]}")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_zlabel("z [mm]")
        ax.legend(fontsize=7)
        top = fig.add_subplot(2, 2, col + 3)
        for q, color, label in ((p_d, "C1", "reference"), (p, "C0", "tool")):
            n = q / np.linalg.norm(q, axis=1)[:, None]
            top.plot(*(r0 * n[:, :2]).T, color=color, lw=1.0, label=label)
        top.set_aspect("equal", adjustable="datalim")
        top.set_xlabel("x [mm]")
        top.set_ylabel("y [mm]")
        top.set_title("seen from above, on the mean radius (the beat removed)", fontsize=8)
        top.legend(fontsize=7)
    save_figure(fig, out / "fig7.png")
    return rows
