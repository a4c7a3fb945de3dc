"""TTE against the transport delay (0-20 ms) for none, dc and dft at 40 rad/s, k_p 20 (not in
the paper): how far the forecast over the commands in flight carries."""

from __future__ import annotations

from pathlib import Path

from .runner import describe, markdown_table, outcome, paper_scenario, run_cases, write_csv


def case(args):

    d, mode, duration = args
    s = paper_scenario(w=40.0, k_p=20.0, feedforward=mode, transport_delay=d, duration=duration)
    return [d * 1e3, mode, outcome(s)[0]["TTE"] * 1e3]


VIA_DAEMON = True


def run(out: Path, short: bool = False, jobs: int | None = None, via_daemon=False) -> list:
    delays = [0.0, 0.01] if short else [0.0, 0.002, 0.005, 0.01, 0.015, 0.02]
    cases = [(d, m, 3.0 if short else 5.0) for m in ("none", "dc", "dft") for d in delays]
    rows = run_cases(case, cases, jobs, "delay", via_daemon)
    header = ["delay_ms", "mode", "tte_mm"]
    write_csv(out / "delay.csv", header, rows)
    fmt = [[f"{r[0]:g}", r[1], f"{r[2]:.4f}"] for r in rows]
    (out / "delay.md").write_text(
        "# Transport delay\n\n" + describe(__doc__) + "\n"
        "dft forecasts the reference to t + delay + T/2 at the proxy pose carried through the "
        "commands still in the delay line (a Smith predictor), so the delay costs almost "
        "nothing; dc and none pay for it in full.\n\n"
        + markdown_table(header, fmt)
        + "\n\n![delay](delay.png)\n"
    )
    from ..plot import pyplot, save_figure

    plt = pyplot()

    fig, ax = plt.subplots(figsize=(5, 3.5))
    for mode in ("none", "dc", "dft"):
        sel = [r for r in rows if r[1] == mode]
        ax.semilogy([r[0] for r in sel], [r[2] for r in sel], "o-", label=mode)
    ax.set_xlabel("transport delay [ms]")
    ax.set_ylabel("TTE [mm]")
    ax.legend()
    save_figure(fig, out / "delay.png")
    return rows
