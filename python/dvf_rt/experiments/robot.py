"""The fixture on a simulated Franka Panda's measured tool (not in the paper): TTE and RTE on
the arm's tool against the true reference on the paper's sphere at 5, 20 and 40 rad/s, k_p 20,
none / dc / dft, the law at 200 and 1000 Hz, the hand dragging through the virtual Omni, the
arm in lockstep under its joint servo (20 Hz, 1 ms: the default, an assumption of the order of
a real one's) and under a near-perfect one (200 Hz, no delay), dft's model of the servo on
and off, with the paper's virtual proxy beside each; the sphere at 5 rad/s and the
beating-heart profile through the daemon (`dvf-rt up --robot kdl`); and what the arm can do at
the start pose against what the sphere asks of it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..config import SERVO_FORECASTS
from .runner import describe, markdown_table, paper_scenario, run_cases, write_csv

# Issue 26's goals on the measured tool [mm] by frequency [rad/s] (lockstep, dft, k_p 20),
# judged with the law at the joints' command rate, as it is to be run on an arm; and on the
# beating-heart profile, through the daemon.
GOALS = {5.0: 0.02, 40.0: 0.1}
HEART_GOAL = 0.05
GOAL_LAW_RATE = 1000.0
REPEATS = 3  # runs of each daemon case: their TTE differs from run to run (the median judged)
DAEMON_CASES = (("sphere", 5.0), ("heart", 0.0))  # (environment, w [rad/s]; the heart's own)
SERVOS = {"20 Hz, 1 ms": (20.0, 0.001), "200 Hz, 0 ms": (200.0, 0.0)}
DEFAULT_SERVO = "20 Hz, 1 ms"
DEFAULT_FORECAST = "full"  # Scenario's servo_forecast: the servo's delay and inverse


def scenario(w, mode, law_rate, robot, servo, duration, forecast=DEFAULT_FORECAST):
    bandwidth, delay = SERVOS[servo]
    return paper_scenario(
        servo_forecast=forecast,
        w=w,
        k_p=20.0,
        feedforward=mode,
        control_rate=law_rate,
        duration=duration,
        robot=robot,
        servo_bandwidth=bandwidth,
        servo_delay=delay,
    )


def case(args):
    from .. import core
    from ..metrics import summary

    w, mode, law_rate, robot, servo, duration, forecast = args
    s = scenario(w, mode, law_rate, robot, servo, duration, forecast)
    run = s.run()
    m = summary(run, settle=s.settle)
    after = run["t"] >= s.settle
    limited = float(np.mean((run["status"][after] & int(core.Status.JOINT_LIMITED)) != 0))
    bent = float(np.mean((run["status"][after] & int(core.Status.TWIST_BENT)) != 0))
    reflex = int(np.bitwise_or.reduce(run["reflex"])) if "reflex" in run else 0
    hold = bool((run["status"] & int(core.Status.HOLD)).any())
    e_max = float(np.max(run["e_p"][after]))
    return [
        w,
        mode,
        law_rate,
        robot,
        servo,
        m["TTE"] * 1e3,
        m["RTE"],
        e_max * 1e3,
        limited,
        bent,
        reflex,
        hold,
        forecast,
    ]


def daemon_case(args):
    """(environment, w, TTE [mm]) through dvf-rt up --robot kdl, the default servo, dft."""
    from . import via_daemon

    environment, w, duration = args
    s = scenario(w or 5.0, "dft", GOAL_LAW_RATE, "panda", DEFAULT_SERVO, duration)
    return [environment, w, via_daemon.run(s, environment)[0]["TTE"] * 1e3]


def daemon_goal(environment: str, w: float) -> float:
    return HEART_GOAL if environment == "heart" else GOALS[w]


def capacity_rows(ws) -> list[list]:
    """(w, demand [m/s^2], capacity [m/s^2]): the sphere's radial acceleration dr w^2 along the
    start's normal against the joints' acceleration capacity at the start pose along it."""
    from ..arm import acceleration_capacity

    s = scenario(5.0, "dft", 200.0, "panda", DEFAULT_SERVO, 1.0)
    arm, q0 = s.arm()
    n = np.asarray(s.start, float)
    capacity = acceleration_capacity(arm, q0, n)
    return [[w, s.dr * w * w, capacity] for w in ws]


def forecast_rows(rows) -> list[list]:
    """(w, then TTE and max e_p [mm] for each of SERVO_FORECASTS, and the ticks bent with
    the default one) of the judged setting: the default servo, dft, the law at 1 kHz."""
    out = []
    for w in sorted({r[0] for r in rows}):
        by = {
            r[12]: r
            for r in rows
            if r[0] == w
            and r[1] == "dft"
            and r[2] == GOAL_LAW_RATE
            and r[3] == "panda"
            and r[4] == DEFAULT_SERVO
        }
        if set(by) == set(SERVO_FORECASTS):
            out.append([w, *(x for f in SERVO_FORECASTS for x in (by[f][5], by[f][7]))])
    return out


def forecast_text(rows) -> str:
    """The servo forecast's table, and the frequencies at which its full model errs more than
    none, said with their max e_p (an episode there, not the mean)."""
    table = forecast_rows(rows)
    worse = [r for r in table if r[5] > r[1]]
    text = (
        "dft's model of the servo (docs/robot.md), on the default servo with the law at 1 kHz: "
        "`none` takes the servo as perfect, `delay` forecasts its delay (the commands waiting "
        "in it carry the pose), `full` adds its inverse on the feed-forward (the default). "
        "TTE and max e_p [mm]:\n\n"
        + markdown_table(
            ["w [rad/s]", *(f"{f}: TTE / max e_p" for f in SERVO_FORECASTS)],
            [[f"{r[0]:g}", *(f"{r[i]:.4f} / {r[i + 1]:.3f}" for i in (1, 3, 5))] for r in table],
        )
    )
    if worse:
        text += (
            "\n\nThe full model errs more than none at "
            + ", ".join(f"{r[0]:g} rad/s (max e_p {r[6]:.3f} mm against {r[2]:.3f})" for r in worse)
            + ": its inverse asks a little more where the joints are already at their limits "
            "(the ticks joint-limited), and an episode of a scaled twist that falls away "
            'leaves the reference for a while (docs/robot.md, "A demand past the arm").'
        )
    return text + "\n\n"


def goal(row) -> str:
    w, mode, law_rate, robot, servo = row[:5]
    limit = GOALS.get(w)
    judged = robot != "none" and mode == "dft" and servo == DEFAULT_SERVO
    if limit is None or not judged or law_rate != GOAL_LAW_RATE or row[12] != DEFAULT_FORECAST:
        return ""
    return f"{limit:g}: " + ("met" if row[5] <= limit else "NOT met")


def run(out: Path, short: bool = False, jobs: int | None = None) -> list:
    """Rows: the in-process cases (w, mode, law rate, robot, servo, TTE, ..., forecast), then
    one row a daemon case ("dvf-rt up", environment, w, median TTE [mm], least, most, goal)."""
    duration = 3.0 if short else 6.0
    ws = (5.0, 20.0, 40.0)
    modes = ("dft",) if short else ("none", "dc", "dft")
    cases = [
        (w, mode, law_rate, robot, DEFAULT_SERVO, duration, DEFAULT_FORECAST)
        for w in ws
        for mode in modes
        for law_rate in (200.0, 1000.0)
        for robot in ("panda", "none")
    ]
    cases += [
        (w, "dft", 1000.0, "panda", DEFAULT_SERVO, duration, f)
        for f in SERVO_FORECASTS
        if f != DEFAULT_FORECAST
        for w in ws
    ]
    cases += [(w, "dft", 1000.0, "panda", "200 Hz, 0 ms", duration, DEFAULT_FORECAST) for w in ws]
    rows = run_cases(case, cases, jobs, "robot")
    header = [
        "omega_rad_s",
        "mode",
        "law_hz",
        "robot",
        "servo",
        "tte_mm",
        "rte_rad",
        "e_p_max_mm",
        "joint_limited",
        "twist_bent",
        "reflex",
        "hold",
        "servo_forecast",
    ]
    write_csv(out / "robot.csv", header, rows)
    # one daemon at a time: two real-time loops on two cores would time each other
    daemon_cases = [(e, w, duration) for e, w in DAEMON_CASES]
    runs = run_cases(daemon_case, daemon_cases * REPEATS, 1, "robot (dvf-rt up)")
    through = []
    for e, w in DAEMON_CASES:
        ttes = sorted(r[2] for r in runs if (r[0], r[1]) == (e, w))
        through.append([e, w, ttes[len(ttes) // 2], ttes[0], ttes[-1], daemon_goal(e, w)])
    write_csv(
        out / "robot_daemon.csv",
        ["environment", "omega_rad_s", "tte_mm", "tte_least_mm", "tte_most_mm", "goal_mm"],
        through,
    )
    caps = capacity_rows(ws)
    write_csv(out / "robot_capacity.csv", ["omega_rad_s", "demand_m_s2", "capacity_m_s2"], caps)

    def tool(r):
        return "proxy" if r[3] == "none" else f"Panda, servo {r[4]}"

    fmt = [
        [
            f"{r[0]:g}",
            r[1],
            f"{r[2]:g}",
            tool(r),
            f"{r[5]:.4f}",
            f"{r[6]:.4f}",
            f"{r[7]:.3f}",
            "" if r[3] == "none" or r[1] != "dft" else r[12],
            "" if r[3] == "none" else f"{100 * r[8]:.1f} %",
            "" if r[3] == "none" else ("none" if r[10] == 0 else f"0x{r[10]:x}"),
            "yes" if r[11] else "no",
            goal(r),
        ]
        for r in rows
    ]
    table_header = [
        "w [rad/s]",
        "ff",
        "law [Hz]",
        "tool",
        "TTE [mm]",
        "RTE [rad]",
        "max e_p [mm]",
        "servo forecast",
        "ticks joint-limited",
        "reflex",
        "HOLD",
        "goal [mm]",
    ]
    cap_fmt = [
        [f"{w:g}", f"{d:.2f}", f"{c:.2f}", "within" if d <= c else f"{d / c:.1f}x past it"]
        for w, d, c in caps
    ]
    (out / "robot.md").write_text(
        "# The fixture on an arm\n\n" + describe(__doc__) + "\n"
        "The tool is the arm's measured one, `FK(q_measured) X_ET`, and the errors are taken "
        "against the true reference. Each joint command keeps the arm's four limits (position, "
        "velocity, acceleration, jerk; docs/robot.md): where the law's twist asks for more, it "
        "is scaled along its screw (`ticks joint-limited`, after the first second) or, when no "
        "multiple of it fits, bent and said. `reflex` is the simulated driver's limit reflex "
        "(none: the command stream kept every limit). The goals are issue 26's, on the default "
        "servo with dft and the law at 1 kHz, the rate the joints are commanded at: at 200 Hz "
        "the law's twist is held for 5 ms and then steps, and the jerk limits make the joints "
        "scale or bend it (compare the rows).\n\n"
        + markdown_table(table_header, fmt)
        + "\n\n"
        + forecast_text(rows)
        + "Through the daemon (`dvf-rt up --robot kdl`: the arm a process of its own, "
        "lockstep on Drake's messages over udpm; the environment peer's states; the law at "
        f"1 kHz, dft, k_p 20), each case run {REPEATS} times, the median judged. The heart is "
        "`dvf-rt env`'s (72 beats/min, three harmonics, respiration):\n\n"
        + markdown_table(
            ["environment", "TTE, median [mm]", "range [mm]", "goal [mm]"],
            [
                [
                    "heart" if e == "heart" else f"sphere, {w:g} rad/s",
                    f"{m:.4f}",
                    f"{lo:.4f} - {hi:.4f}",
                    f"{g:g}: " + ("met" if m <= g else "NOT met"),
                ]
                for e, w, m, lo, hi, g in through
            ],
        )
        + "\n\nWhat the sphere asks of the tool at the start (its radial acceleration "
        "dr w^2 along the start's normal) against what the Panda's joint acceleration limits "
        "allow there along that direction (`dvf_rt.arm.acceleration_capacity`, from rest):\n\n"
        + markdown_table(["w [rad/s]", "demand [m/s^2]", "capacity [m/s^2]", ""], cap_fmt)
        + "\n\nA demand past the capacity cannot be met by any command within the limits; "
        "the servo's lag and the jerk limits cost more before that (the 200 Hz servo's rows "
        "separate the two).\n\n![robot](robot.png)\n"
    )
    from ..plot import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 3.5))
    for robot, servo, law_rate, forecast, style in (
        ("none", DEFAULT_SERVO, 1000.0, DEFAULT_FORECAST, "s--"),
        ("panda", DEFAULT_SERVO, 200.0, DEFAULT_FORECAST, "o-"),
        ("panda", DEFAULT_SERVO, 1000.0, DEFAULT_FORECAST, "o-"),
        ("panda", DEFAULT_SERVO, 1000.0, "none", "x:"),
        ("panda", "200 Hz, 0 ms", 1000.0, DEFAULT_FORECAST, "^-"),
    ):
        sel = [
            r
            for r in rows
            if r[1] == "dft"
            and r[2] == law_rate
            and r[3] == robot
            and (robot == "none" or (r[4] == servo and r[12] == forecast))
        ]
        label = "proxy" if robot == "none" else f"Panda, servo {servo}, forecast {forecast}"
        ax.semilogy(
            [r[0] for r in sel], [r[5] for r in sel], style, label=f"{label}, {law_rate:g} Hz"
        )
    ax.set_xlabel("w [rad/s]")
    ax.set_ylabel("TTE [mm], dft")
    ax.legend(fontsize=7)
    save_figure(fig, out / "robot.png")
    return rows + [["dvf-rt up", *r] for r in through]
