"""The paper's experiments, short versions: files written, and the trends the paper claims."""

import csv
import subprocess
import sys

import numpy as np
import pytest

from dvf_rt.experiments import EXPERIMENTS


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("experiments")
    rows = {name: exp.run(out, short=True, jobs=2) for name, exp in EXPERIMENTS.items()}
    return out, rows


def test_every_experiment_writes_csv_markdown_and_png(results):
    out, _ = results
    for name in EXPERIMENTS:
        for ext in ("csv", "md", "png"):
            assert (out / f"{name}.{ext}").stat().st_size > 0, (name, ext)
    with open(out / "fig5.csv") as f:
        assert next(csv.reader(f)) == ["omega_rad_s", "mode", "kp", "tte_mm", "rte_rad"]


def tte(rows, w, mode):
    return next(r[3] for r in rows if r[0] == w and r[1] == mode)


def test_fig5_tte_without_feedforward_grows_and_dft_beats_dc_beats_none(results):
    rows = results[1]["fig5"]
    assert tte(rows, 0.0, "none") < tte(rows, 20.0, "none") < tte(rows, 40.0, "none")
    assert tte(rows, 40.0, "dft") < tte(rows, 40.0, "dc") < tte(rows, 40.0, "none")


def test_the_forecast_over_commands_in_flight_carries_the_delay(results):
    rows = {(r[0], r[1]): r[2] for r in results[1]["delay"]}
    assert rows[(10.0, "dft")] < 1.1 * rows[(0.0, "dft")]
    assert rows[(10.0, "dc")] > 3 * rows[(0.0, "dc")]  # dc pays for the delay


def test_through_the_daemon_the_accuracy_goals_are_met_and_it_is_as_accurate_as_the_simulator(
    results,
):
    """The accuracy experiment: the simulator's six cases and dvf-rt up's four, each daemon
    case REPEATS times (its median within its range). Issue 24's goals hold on the median of
    the 1 kHz law's rows, as the report says; with the paper's 200 Hz law the daemon's TTE is
    within 1.5x of the simulator's with the analytic sphere (it was 5x before the generator
    stamped its states from one clock reading and the forecast had a third-order term)."""
    from dvf_rt.experiments.accuracy import GOALS, REPEATS, goal

    out, rows = results
    rows = rows["accuracy"]
    daemon = [r for r in rows if r[0] == "dvf-rt up"]
    assert len(rows) == 10 and len(daemon) == 4 and REPEATS >= 3
    for r in daemon:
        assert 0.0 < r[4] <= r[3] <= r[5] < 1.0, r  # finite, sub-millimetre
    judged = [r for r in daemon if r[1] == 1000.0]
    assert sorted(r[2] for r in judged) == sorted(GOALS)
    text = (out / "accuracy.md").read_text()
    sim = {(r[1], r[2]): r[3] for r in rows if r[0] == "simulate"}
    for r in judged:
        assert r[3] <= GOALS[r[2]], r
        assert goal(r).endswith(": met") and f"{r[3]:.4f}" in text
    for r in daemon:
        if r[1] == 200.0:
            assert r[3] <= 1.5 * sim[(200.0, 0.0)], (r, sim)
    assert sim[(1000.0, 0.0)] < sim[(200.0, 0.0)]  # the law's rate is what the error follows


def test_table2_double_geodesic_takes_the_shortest_path_and_rotation_is_shared(results):
    rows = {r[0]: r for r in results[1]["table2"]}
    path = {law: r[3] for law, r in rows.items()}
    assert path["double_geodesic"] < path["logarithmic"] < path["separate"]
    assert path["double_geodesic"] == pytest.approx(50.0, rel=1e-3)  # the straight line
    rte = [r[2] for r in rows.values()]
    assert max(rte) == pytest.approx(min(rte), rel=1e-9)


def test_fig4_k_p_sets_the_speed_of_convergence(results):
    settling = [r[1] for r in results[1]["fig4"]]
    assert all(a > b for a, b in zip(settling, settling[1:]))


def test_table5_the_operator_owns_the_preferred_directions(results):
    t = {r[0]: r[1:] for r in results[1]["table5"]}
    assert t["wz"][2] > 0.95 and t["vx"][3] > 0.95 and t["vy"][4] > 0.95
    assert abs(t["vz"][5]) < 0.5  # the controller owns the deforming direction


def test_table4_rte_grows_as_the_rt_ratio_falls(results):
    for intensity in ("low", "medium", "high"):
        rte = [r[4] for r in results[1]["table4"] if r[0] == intensity]  # ratios 4, 2, 1, 0.5
        assert all(a < b for a, b in zip(rte, rte[1:])), (intensity, rte)


def test_table4_rfi_falls_as_the_rt_ratio_grows(results):
    for intensity in ("low", "medium", "high"):
        rfi = [r[2] for r in results[1]["table4"] if r[0] == intensity]  # ratios 4, 2, 1, 0.5
        assert all(a < b for a, b in zip(rfi, rfi[1:])), (intensity, rfi)


def test_table4_says_what_the_paper_shows_and_what_the_rows_show():
    """The page's prose is computed: the paper's RFI does not fall at every step (its values
    in PAPER), RTE does in both; a row set whose RFI rises at one step is said not to fall,
    and the reason for a fall is then not given."""
    from dvf_rt.experiments.table4 import PAPER, discussion

    falling = [[i, k, 0.5 - 0.02 * k, 1.0, 0.1 / k, 0.0002] for i, k in PAPER]
    text = discussion(falling)
    assert "in no steady order (falling at every step at every intensity: no)" in text
    assert "(in the paper: yes)" in text and "falling at every step at every intensity: yes" in text
    assert "It falls because" in text
    rising = [[i, k, 0.5 + (0.1 if k == 2.0 else 0.0), 1.0, 0.1 / k, 0.0002] for i, k in PAPER]
    text = discussion(rising)
    assert text.count("falling at every step at every intensity: no") == 2
    assert "It falls because" not in text


def test_fig6_the_compliance_keeps_the_shaft_on_the_normal_under_a_pivot(results):
    rows = {r[0]: r for r in results[1]["fig6"]}
    assert rows["pivot"][2] < rows["force"][2]


def test_fig7_the_hand_decides_the_path_on_the_beating_sphere(results):
    rows = {r[0]: r for r in results[1]["fig7"]}
    line, circle = rows["line"], rows["circle"]
    assert line[3] > 5.0 and line[4] < 0.05  # mm: it travels along x and strays < 0.05 mm
    # the circle's radius is the one the turning force asks for: 5 mm/s / (2 pi 0.25 Hz)
    assert circle[3] == pytest.approx(5.0 / (2 * np.pi * 0.25), rel=0.1)
    assert line[1] < 0.005 and circle[1] < 0.005  # mm TTE at 5 rad/s


def test_the_accuracy_goals_at_40_rad_s_are_met(results):
    """TTE at most 0.026 mm without transport delay, 0.04 mm with 10 ms (k_p 20, dft)."""
    rows = {(r[0], r[1]): r[2] for r in results[1]["delay"]}
    assert rows[(0.0, "dft")] <= 0.026
    assert rows[(10.0, "dft")] <= 0.04


def test_the_robot_experiment_meets_its_5_rad_s_goal_and_says_what_the_arm_can_do(results):
    """On the simulated Panda's measured tool: issue 26's 5 rad/s goal is met and said, in
    process and through the daemon, and its heart-profile goal through the daemon; an arm
    row is judged only with dft on the default servo and the 1 kHz law; the 40 rad/s demand is
    reported past the start pose's acceleration capacity (the reason its goal is not met);
    the arm runs keep the driver's limits (no reflex) and never HOLD."""
    from dvf_rt.experiments.robot import (
        DEFAULT_FORECAST,
        DEFAULT_SERVO,
        GOAL_LAW_RATE,
        GOALS,
        forecast_rows,
    )

    out, rows = results
    rows = rows["robot"]
    daemon = [r[1:] for r in rows if r[0] == "dvf-rt up"]  # (environment, w, median, ...)
    assert sorted(r[0] for r in daemon) == ["heart", "sphere"]
    for _, _, median, least, most, goal in daemon:  # through dvf-rt up --robot
        assert 0.0 < least <= median <= most < 1.0
        assert median <= goal
    rows = [r for r in rows if r[0] != "dvf-rt up"]
    arm = [r for r in rows if r[3] == "panda"]
    assert arm and all(r[10] == 0 and not r[11] for r in arm)
    judged = [
        r
        for r in arm
        if r[1] == "dft"
        and r[4] == DEFAULT_SERVO
        and r[2] == GOAL_LAW_RATE
        and r[12] == DEFAULT_FORECAST
    ]
    at5 = [r for r in judged if r[0] == 5.0]
    assert len(at5) == 1 and at5[0][5] <= GOALS[5.0]
    text = (out / "robot.md").read_text()
    assert text.count(f"{GOALS[5.0]:g}: met") == len(at5) + 1  # and the daemon's sphere
    with open(out / "robot_capacity.csv") as f:
        caps = {float(w): (float(d), float(c)) for w, d, c in list(csv.reader(f))[1:]}
    assert caps[5.0][0] < caps[5.0][1] < caps[40.0][0]  # 40 rad/s asks past the capacity
    assert "x past it" in text
    # dft's model of the servo: at 5 rad/s its delay errs less than none, its inverse less still
    forecast = {r[0]: r for r in forecast_rows(rows)}
    assert set(forecast) == {5.0, 20.0, 40.0}
    assert forecast[5.0][5] < forecast[5.0][3] < forecast[5.0][1], forecast[5.0]
    assert "`full` adds its inverse" in text


def test_tracking_forecasts_better_than_the_baselines_and_the_loop_follows_the_true_heart(results):
    """The tracking experiment (issue 25): with the ECG the forecast beats holding the last
    frame and extrapolating the last two by its goal's factor on every modality and meets the
    ultrasound goal, said on the page; every error source's row is there; through dvf-rt up
    --observe the tool follows the true surface within the loop goals (its short runs: 12 s,
    8 of them warm-up, a quarter more allowed); a higher jerk limit errs less and publishes a
    rougher surface, and the jerk-limited blend-out errs less than the fixed one it replaced."""
    from dvf_rt.experiments.tracking import BUDGET, FACTOR, GOALS, MODALITIES, TRADES

    out, rows = results
    rows = rows["tracking"]
    loops = {(r[1], r[2]): r[3] for r in rows if r[0] == "dvf-rt up"}
    rows = [r for r in rows if r[0] != "dvf-rt up"]
    for m in MODALITIES:
        (run,) = [r for r in rows if r[0] == m and r[1] and r[3] == "as run"]
        forecast, held, linear = run[4:7]
        assert held >= FACTOR * forecast and linear >= FACTOR * forecast, run
        assert {r[3] for r in rows if r[0] == m} == {b[0] for b in BUDGET} | {t[0] for t in TRADES}
        assert 0.0 < loops[(m, "proxy")] <= 1.25 * GOALS[m][1], loops
        (soft, rough, fixed) = ([r for r in rows if r[0] == m and r[3] == t[0]][0] for t in TRADES)
        # a higher jerk limit: less error, a rougher surface (its acceleration), and back
        assert rough[4] < run[4] < soft[4] and rough[12] > run[12] > soft[12], (rough, run, soft)
        assert fixed[4] > run[4], (fixed, run)
    assert 0.0 < loops[("ultrasound", "panda")] < 5.0, loops  # the arm: reported, not judged
    (us,) = [r for r in rows if r[0] == "ultrasound" and r[1] and r[3] == "as run"]
    assert us[4] <= GOALS["ultrasound"][0]
    assert f"{GOALS['ultrasound'][0]:g}: met" in (out / "tracking.md").read_text()


def test_all_writes_one_report_with_every_experiment(tmp_path):
    out = tmp_path / "experiments"
    done = subprocess.run(
        [sys.executable, "-m", "dvf_rt.cli", "experiment", "all", "--short", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    text = (tmp_path / "experiments.md").read_text()
    for name in EXPERIMENTS:
        assert f"({name}: " in text and f"](experiments/{name}.png)" in text, name
    assert "| 0 | 0.0" in text and "met" in text  # the accuracy table
    assert "dft < dc < none" in text


def test_via_daemon_runs_the_cases_through_dvf_rtd_and_its_peers(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "dvf_rt.cli", "experiment", "fig4", "--short", "--via-daemon"]
        + ["--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    with open(tmp_path / "fig4.csv") as f:
        rows = [[float(x) for x in r] for r in list(csv.reader(f))[1:]]
    # k_p 2, 5, 10, 20. The sphere beats on while the daemon waits to be armed, so the error
    # it starts from depends on the phase at arming (from 0 to 7 mm): no ordering is sure, but
    # at k_p 20 any start settles within ln(7 / 0.05) / 20 = 0.25 s (0.5 s allowed).
    settling = {r[0]: r[1] for r in rows}
    assert settling[20.0] <= 0.5, settling
    assert all(r[2] < 0.05 for r in rows if r[0] >= 5.0), rows  # mm: settled by the end
    bad = subprocess.run(
        [sys.executable, "-m", "dvf_rt.cli", "experiment", "fig4", "--jobs", "0"],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "--jobs 0: expected >= 1" in bad.stderr
