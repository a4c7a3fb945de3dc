"""TTE at 40 rad/s, k_p 20, dft, no transport delay, the hand dragging along x through the
virtual Omni, by the path the environment takes to the law and by the law's rate: the
simulator with the analytic sphere; the simulator with the sphere known only as states sampled
at 1000 or 500 Hz and extrapolated, as the daemon does; and `dvf-rt up`, the environment peer's
states over udpm to dvf-rtd (each case in a network namespace of its own as root)."""

from __future__ import annotations

from pathlib import Path

from .runner import describe, markdown_table, paper_scenario, run_cases, write_csv

# Through the daemon, the goals of issue 24 [mm], by the environment's rate [Hz].
GOALS = {1000.0: 0.010, 500.0: 0.012}
PATHS = ("simulate", "dvf-rt up")


def scenario(control_rate: float, environment_rate: float, duration: float):

    return paper_scenario(
        w=40.0,
        k_p=20.0,
        feedforward="dft",
        control_rate=control_rate,
        environment_rate=environment_rate,
        duration=duration,
    )


REPEATS = 3  # runs of each daemon case: their TTE differs from run to run (the median judged)


def case(args):
    from ..metrics import summary

    path, control_rate, environment_rate, duration = args
    s = scenario(control_rate, environment_rate, duration)
    if path == "dvf-rt up":
        from . import via_daemon

        tte = via_daemon.run(s)[0]["TTE"]
    else:
        tte = summary(s.run(), settle=s.settle)["TTE"]
    return [path, control_rate, environment_rate, tte * 1e3]


def goal(row) -> str:
    """'met' / 'NOT met' for a row through the daemon with a goal (by its median), else ''."""
    limit = GOALS.get(row[2]) if row[0] == "dvf-rt up" and row[1] == 1000.0 else None
    if limit is None:
        return ""
    return f"{limit:g}: " + ("met" if row[3] <= limit else "NOT met")


def run(out: Path, short: bool = False, jobs: int | None = None) -> list:
    """Rows (path, law rate, environment rate, TTE [mm], least, most): a daemon case's TTE is
    the median of REPEATS runs, with the least and the most of them."""
    duration = 4.0 if short else 10.0
    rates = (200.0, 1000.0)
    sim = [("simulate", c, e, duration) for c in rates for e in (0.0, 1000.0, 500.0)]
    daemon = [("dvf-rt up", c, e, duration) for c in rates for e in (1000.0, 500.0)]
    rows = [[*r, r[3], r[3]] for r in run_cases(case, sim, jobs, "accuracy (simulate)")]
    # one daemon at a time: two real-time loops on two cores would time each other
    runs = run_cases(case, daemon * REPEATS, 1, "accuracy (dvf-rt up)")
    for c in daemon:
        ttes = sorted(r[3] for r in runs if tuple(r[:3]) == c[:3])
        rows.append([*c[:3], ttes[len(ttes) // 2], ttes[0], ttes[-1]])
    header = ["path", "control_hz", "environment_hz", "tte_mm", "tte_least_mm", "tte_most_mm"]
    write_csv(out / "accuracy.csv", header, rows)

    def env(rate):
        return "analytic" if rate == 0 else f"states at {rate:g} Hz"

    def spread(r):
        return f"{r[4]:.4f} - {r[5]:.4f}" if r[0] == "dvf-rt up" else ""

    fmt = [[r[0], f"{r[1]:g}", env(r[2]), f"{r[3]:.4f}", spread(r), goal(r)] for r in rows]
    (out / "accuracy.md").write_text(
        "# Accuracy by path and law rate\n\n" + describe(__doc__) + "\n"
        "The law runs at the control rate; the reference it tracks is looked up at the instant "
        "its command acts on average, `t + delay + T/2`, extrapolated there from the newest "
        "state by its Taylor polynomial, the third derivative from the change of acceleration "
        "since the state before (docs/math.md). The goal through the daemon (issue 24) is "
        "for the law at the haptic rate, 1 kHz; 200 Hz is the paper's rate. Each daemon case ran "
        f"{REPEATS} times (`dvf-rt up` as it runs by default: authenticated, the peers' "
        "stamps mapped by this host's wall clock): the TTE is their median, the range the "
        "least and the most of them; the goal is judged on the median.\n\n"
        + markdown_table(
            ["path", "law [Hz]", "environment", "TTE [mm]", "range [mm]", "goal [mm]"], fmt
        )
        + "\n\n![accuracy](accuracy.png)\n"
    )
    from ..plot import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    labels = [f"{r[0]}\n{r[1]:g} Hz law\n{env(r[2])}" for r in rows]
    ax.bar(range(len(rows)), [r[3] * 1e3 for r in rows])
    ax.set_xticks(range(len(rows)), labels, fontsize=5)
    ax.set_yscale("log")
    ax.set_ylabel("TTE [um]")
    ax.set_title("40 rad/s, k_p 20, dft")
    save_figure(fig, out / "accuracy.png")
    return rows
