"""Figures of a run: errors and manual wrench over time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .codes import ARMED, safety_names


def length_label(x: float) -> str:
    """A length [m] in the unit that shows it, 3 significant digits: um below 1 mm, else mm
    (0.41 um, not 0.000 mm)."""
    if not np.isfinite(x):
        return "n/a"
    return f"{x * 1e6:.3g} um" if abs(x) < 1e-3 else f"{x * 1e3:.3g} mm"


def angle_label(x: float) -> str:
    """An angle [rad] likewise: mrad below 0.01 rad, else rad."""
    if not np.isfinite(x):
        return "n/a"
    return f"{x * 1e3:.3g} mrad" if abs(x) < 1e-2 else f"{x:.3g} rad"


def pyplot():
    """matplotlib.pyplot on the headless Agg backend (raises ImportError without matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: str | Path, tight: bool = True) -> Path:
    """Write fig as a PNG at `path` (its folder made), then close it."""
    if tight:
        fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    pyplot().close(fig)
    return path


def plot_run(run: dict, path: str | Path, title: str = "") -> Path:
    """Write a PNG of e_p [mm], e_r [rad] and the manual wrench F^b of a simulate() run."""
    plt = pyplot()

    t = run["t"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    # log scales: the approach spans millimetres, the steady state microns
    axes[0].semilogy(t, 1e3 * run["e_p"], lw=0.8)
    axes[0].set_ylabel("e_p = |p - p_d| [mm]")
    axes[1].semilogy(t, run["e_r"], lw=0.8, color="tab:orange")
    axes[1].set_ylabel("e_r = |psi| [rad]")
    labels = ["m_x", "m_y", "m_z", "f_x", "f_y", "f_z"]
    F = run["F_T"]
    for i in range(3, 6):
        axes[2].plot(t, F[:, i], lw=0.8, label=f"{labels[i]} [N]")
    if "F_hand_T" in run and not np.array_equal(run["F_hand_T"], F):
        for i in range(3, 6):  # the hand's true wrench behind the estimate
            axes[2].plot(t, run["F_hand_T"][:, i], lw=0.6, ls=":", color=f"C{i - 3}")
    if np.any(F[:, :3]):
        for i in range(3):
            axes[2].plot(t, F[:, i], lw=0.8, ls="--", label=f"{labels[i]} [N m]")
    axes[2].set_ylabel("manual wrench F^b\n(dotted: true hand)")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(ncol=6, fontsize=7, loc="upper right")
    for ax in axes:
        ax.grid(alpha=0.3)
    if title:
        axes[0].set_title(title, fontsize=9)
    return save_figure(fig, path)


def plot_report(
    run: dict, table: np.ndarray | None, band: float, settled: float, path: str | Path, title: str
) -> Path:
    """dvf-rt report's figure of a daemon run: e_p on a log scale with the settling band and
    the settling time, the safety state, and Table 5 (V_C^b against F^b) as a heat map."""
    plt = pyplot()

    fig = plt.figure(figsize=(11, 6))
    grid = fig.add_gridspec(2, 2, width_ratios=(1.6, 1), height_ratios=(3, 1))
    ax = fig.add_subplot(grid[0, 0])
    t = run["t"]
    ax.semilogy(t, run["e_p"] * 1e3, lw=0.7)
    ax.axhline(band * 1e3, color="k", ls=":", lw=0.8, label=f"band {length_label(band)}")
    armed = np.flatnonzero(run["safety"] == ARMED)
    if len(armed) and np.isfinite(settled):
        ax.axvline(t[armed[0]] + settled, color="C3", lw=0.8, label=f"settled {settled:.2f} s")
    ax.set_ylabel("e_p [mm]")
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3, which="both")
    safety = fig.add_subplot(grid[1, 0], sharex=ax)
    safety.step(t, run["safety"], where="post")
    safety.set_yticks(list(safety_names()), list(safety_names().values()))
    safety.set_xlabel("run time [s]")
    heat = fig.add_subplot(grid[:, 1])
    names_v, names_f = ("wx", "wy", "wz", "vx", "vy", "vz"), ("mx", "my", "mz", "fx", "fy", "fz")
    if table is None:
        heat.text(0.5, 0.5, "Table 5: too few armed cycles", ha="center", va="center")
        heat.set_axis_off()
    else:
        image = heat.imshow(np.nan_to_num(table), cmap="coolwarm", vmin=-1.0, vmax=1.0)
        for i in range(6):
            for j in range(6):
                value = table[i, j]
                text = "n/a" if not np.isfinite(value) else f"{value:.2f}"
                heat.text(j, i, text, ha="center", va="center", fontsize=7)
        heat.set_xticks(range(6), [f"{n} (F^b)" for n in names_f], rotation=45, fontsize=8)
        heat.set_yticks(range(6), [f"{n} (V_C^b)" for n in names_v], fontsize=8)
        heat.set_title("Table 5: Pearson correlation [-]", fontsize=9)
        fig.colorbar(image, ax=heat, fraction=0.046)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)
