"""Table 5: Pearson correlation of each component of F^b with each of V_C^b (admittance output
plus log-error feedback) while the operator drags the tool randomly on the sphere (5 rad/s,
k_p 10), with 99 % confidence intervals (Fisher z)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .runner import describe, markdown_table, paper_scenario, run_cases, write_csv

ROWS = ("wx", "wy", "wz", "vx", "vy", "vz")
COLS = ("mx", "my", "mz", "fx", "fy", "fz")
PAPER = np.array(
    [
        [0.761, -0.192, -0.051, -0.003, -0.940, -0.692],
        [-0.046, 0.880, 0.092, 0.922, -0.058, 0.114],
        [-0.545, -0.043, 1.000, 0.173, 0.048, 0.021],
        [-0.127, 0.889, 0.134, 0.998, -0.040, 0.106],
        [-0.754, 0.127, 0.091, -0.044, 0.998, 0.676],
        [0.006, 0.039, 0.016, 0.079, -0.029, 0.012],
    ]
)


def case(args):
    from ..metrics import correlation_table

    duration, seed = args
    # The hand on the proxy directly: a person's random drag and twist (band-limited noise of
    # moment and force); through the Omni's passive gimbal little moment would arrive.
    s = paper_scenario(w=5.0, k_p=10.0, wrench="noise", hand="script", duration=duration, seed=seed)
    run = s.run()
    keep = run["t"] >= s.settle
    V_C = run["V_adm"][keep] + run["V_fb"][keep]
    # one sample per control cycle (the command changes at 200 Hz)
    V_C, F = V_C[::5], run["F_T"][keep][::5]
    return correlation_table(V_C, F), len(F)


def interval(r: float, n: int, z99: float = 2.5758) -> tuple[float, float]:
    """99 % confidence interval of a Pearson r from n samples (Fisher z), an independent-sample
    approximation (the samples are autocorrelated: the interval is optimistic)."""
    if not np.isfinite(r) or abs(r) >= 1.0:
        return r, r
    z, se = math.atanh(r), 1.0 / math.sqrt(n - 3)
    return math.tanh(z - z99 * se), math.tanh(z + z99 * se)


def run(out: Path, short: bool = False, jobs: int | None = None) -> list:
    [(table, n)] = run_cases(case, [(20.0 if short else 300.0, 5)], jobs, "table5")
    header = ["row", *COLS]
    rows = [[name, *[float(x) for x in table[i]]] for i, name in enumerate(ROWS)]
    write_csv(out / "table5.csv", header, rows)
    cells = []
    for i, name in enumerate(ROWS):
        cells.append(
            [name]
            + [
                f"{table[i, j]:.3f} [{interval(table[i, j], n)[0]:.3f}, "
                f"{interval(table[i, j], n)[1]:.3f}] ({PAPER[i, j]:.3f})"
                for j in range(6)
            ]
        )
    (out / "table5.md").write_text(
        "# Table 5: correlation of the manual wrench and the proxy velocity\n\n"
        + describe(__doc__)
        + f"\nEach cell: ours [99 % interval] (paper), from {n} control cycles.\n\n"
        + markdown_table(["", *COLS], cells)
        + "\n\nAs in the paper, rotation about the shaft and the tangent translations follow the "
        "matching manual components nearly one to one (wz-mz, vx-fx, vy-fy), and v_z is "
        "independent of the hand: the controller owns the deforming direction. The cross terms "
        "wx-fy and wy-fx appear too (the paper: -0.94 and 0.92): dragging the tool along the "
        "surface turns the normal under it, and the rotational feedback tilts the tool with the "
        "drag. The moment columns mx, my differ: the scripted operator's moments are noise "
        "independent of its forces, a person's are not.\n\n![table5](table5.png)\n"
    )
    from ..plot import pyplot, save_figure

    plt = pyplot()

    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    for ax, data, title in ((axes[0], table, "ours"), (axes[1], PAPER, "paper")):
        im = ax.imshow(data, vmin=-1, vmax=1, cmap="RdBu_r")
        ax.set_xticks(range(6), COLS)
        ax.set_yticks(range(6), ROWS)
        ax.set_title(title)
    fig.colorbar(im, ax=axes, shrink=0.8)
    save_figure(fig, out / "table5.png", tight=False)
    return rows
