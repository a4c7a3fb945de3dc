"""Fig. 5: TTE and RTE against the deforming frequency (0-40 rad/s) for feed-forward none, dc
and dft and several k_p (R-T ratio 1, c_r 0.1, c_p 100 mm/s per N, the hand dragging back and
forth along x through the device)."""

from __future__ import annotations

from pathlib import Path

from .runner import (
    WHY_DIFFERENT,
    describe,
    markdown_table,
    outcome,
    paper_scenario,
    run_cases,
    write_csv,
)


def case(args):

    w, mode, kp, duration = args
    s = paper_scenario(w=w, feedforward=mode, k_p=kp, k_r=1.0, c_r=0.1, c_p=0.1, duration=duration)
    m, _ = outcome(s)
    return [w, mode, kp, m["TTE"] * 1e3, m["RTE"]]


VIA_DAEMON = True


def run(out: Path, short: bool = False, jobs: int | None = None, via_daemon=False) -> list:
    omegas = [0.0, 20.0, 40.0] if short else [0.0, 5.0, 10.0, 20.0, 30.0, 40.0]
    gains = [10.0] if short else [5.0, 10.0, 20.0]
    duration = 3.0 if short else 6.0
    cases = [(w, m, k, duration) for k in gains for m in ("none", "dc", "dft") for w in omegas]
    rows = run_cases(case, cases, jobs, "fig5", via_daemon)
    header = ["omega_rad_s", "mode", "kp", "tte_mm", "rte_rad"]
    write_csv(out / "fig5.csv", header, rows)
    fmt = [[f"{r[0]:g}", r[1], f"{r[2]:g}", f"{r[3]:.4f}", f"{r[4]:.4f}"] for r in rows]
    (out / "fig5.md").write_text(
        "# Fig. 5: tracking error against deforming frequency\n\n"
        + describe(__doc__)
        + "\nThe paper shows (no table): TTE grows with frequency; DC is better than none and "
        "DFT much better than DC; RTE stays nearly independent of the frequency.\n\n"
        + markdown_table(header, fmt)
        + "\n\n"
        + WHY_DIFFERENT
        + "\n\n![fig5](fig5.png)\n"
    )
    plot(out / "fig5.png", rows, gains)
    return rows


def plot(path: Path, rows: list, gains: list) -> None:
    from ..plot import pyplot, save_figure

    plt = pyplot()

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for mode, marker in (("none", "o"), ("dc", "s"), ("dft", "^")):
        for kp, ls in zip(gains, ("-", "--", ":")):
            sel = [r for r in rows if r[1] == mode and r[2] == kp]
            label = f"{mode}, k_p {kp:g}"
            axes[0].semilogy(
                [r[0] for r in sel], [r[3] for r in sel], ls, marker=marker, label=label
            )
            axes[1].plot([r[0] for r in sel], [r[4] for r in sel], ls, marker=marker, label=label)
    axes[0].set_ylabel("TTE [mm]")
    axes[1].set_ylabel("RTE [rad]")
    # from zero, so that an RTE independent of the frequency reads as the flat line it is
    axes[1].set_ylim(0, 1.2 * max(r[4] for r in rows))
    for ax in axes:
        ax.set_xlabel("deforming frequency [rad/s]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    save_figure(fig, path)
