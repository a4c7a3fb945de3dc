"""Fig. 6: (a, b) a time-varying force along x and the errors it causes; (c, d) pivoting the pen
about an arbitrary axis and the errors it causes (k_p 2, 5 rad/s, R-T ratio 1, c_r 0.1,
c_p 100 mm/s per N)."""

from __future__ import annotations

from pathlib import Path

from .runner import describe, markdown_table, paper_scenario, run_cases, write_csv

AXIS = (1.0, 1.0, 0.5)  # the pivot axis (world), an arbitrary one


def case(args):
    from ..metrics import summary

    kind, duration = args
    kw = (
        dict(wrench="sinusoid", axis=(1.0, 0.0, 0.0))
        if kind == "force"
        else dict(wrench="pivot", axis=AXIS, moment=0.5)
    )
    s = paper_scenario(w=5.0, k_p=2.0, k_r=1.0, hand="script", duration=duration, **kw)
    run = s.run()
    m = summary(run, settle=s.settle)
    return [kind, m["TTE"] * 1e3, m["RTE"]], (run["t"], run["F_T"], run["e_p"], run["e_r"])


def run(out: Path, short: bool = False, jobs: int | None = None) -> list:
    results = run_cases(
        case, [(k, 4.0 if short else 10.0) for k in ("force", "pivot")], jobs, "fig6"
    )
    rows = [r for r, _ in results]
    write_csv(out / "fig6.csv", ["operation", "tte_mm", "rte_rad"], rows)
    pivot_rte = next(r[2] for r in rows if r[0] == "pivot")
    (out / "fig6.md").write_text(
        "# Fig. 6: errors under manual force and manual torque\n\n"
        + describe(__doc__)
        + "\n"
        + markdown_table(
            ["operation", "TTE [mm]", "RTE [rad]"],
            [[r[0], f"{r[1]:.4f}", f"{r[2]:.4f}"] for r in rows],
        )
        + "\n\nThe drag along x moves the tool in the tangent plane, and the normal turning under "
        "it gives the rotational error. The pivot, unlike the paper's, barely tilts the shaft "
        f"(RTE {pivot_rte:.4f} rad, the table's): the compliance lets only the rotation about "
        "the shaft through, "
        "and the log-error feedback returns any tilt. In the paper the shaft deviates under the "
        "pivot, which a person's coupled drag and the test bed's delays allow. The hand here "
        "acts on the proxy directly (the virtual Omni's gimbal passes little torque).\n\n"
        "![fig6](fig6.png)\n"
    )
    from ..plot import pyplot, save_figure

    plt = pyplot()

    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for col, (row, (t, F, e_p, e_r)) in enumerate(results):
        part = slice(3, 6) if row[0] == "force" else slice(0, 3)
        names = ("f_x", "f_y", "f_z") if row[0] == "force" else ("m_x", "m_y", "m_z")
        for i, name in enumerate(names):
            axes[0, col].plot(t, F[:, part][:, i], lw=0.8, label=name)
        axes[0, col].set_title(f"({'ab'[col] if col == 0 else 'c'}) {row[0]}")
        axes[0, col].legend(fontsize=7)
        axes[1, col].plot(t, e_p * 1e3, label="e_p [mm]")
        axes[1, col].plot(t, e_r, label="e_r [rad]")
        axes[1, col].legend(fontsize=7)
        axes[1, col].set_xlabel("t [s]")
    axes[0, 0].set_ylabel("manual wrench, tool frame")
    axes[1, 0].set_ylabel("error")
    save_figure(fig, out / "fig6.png")
    return rows
