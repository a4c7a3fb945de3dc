"""Figures of a run: errors and manual wrench over time."""

from __future__ import annotations

from pathlib import Path

import numpy as np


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
    axes[0].plot(t, 1e3 * run["e_p"], lw=0.8)
    axes[0].set_ylabel("e_p = |p - p_d| [mm]")
    axes[1].plot(t, run["e_r"], lw=0.8, color="tab:orange")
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
