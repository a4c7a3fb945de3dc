"""The benchmark suite's oracle and baselines: the numpy cycle agrees with the core, the
hand-written baselines give the core's outputs, and a smoke run of dvf-rt bench produces
every row (its timings are not tested: speed is measured in benchmarks, never in tests)."""

import json
import subprocess
import sys

import numpy as np
import pytest

from dvf_rt import core
from dvf_rt.bench.baselines import bench_pose, joint_sample, oracle_cycle
from dvf_rt.device import load_model


def test_numpy_oracle_of_the_cycle_agrees_with_the_core():
    """The whole tick: estimator (eq. 29), sphere reference, law with dft and limits, proxy."""
    sphere = core.Sphere([0.0, 0.0, 0.0], 0.015, 0.005, 40.0)
    cfg = core.ControllerConfig(k_p=20.0, feedforward="dft")
    cycle = core.RtCycle(sphere, bench_pose(), device=load_model(), controller=cfg)
    oracle = oracle_cycle(k_p=20.0)
    worst = np.zeros(3)
    for k in range(1500):
        q = joint_sample(k)
        out = cycle.update(q=q, t_q=1e-3 * k)
        F, V = oracle.update(q)
        worst = np.maximum(
            worst,
            [
                np.abs(out.F_T - F).max(),
                np.abs(out.V_cmd_T - V).max(),
                np.abs(cycle.pose - oracle.g).max(),
            ],
        )
    assert np.abs(out.F_T).max() > 1e-3 and np.abs(out.V_cmd_T).max() > 1e-3  # not vacuous
    assert worst[0] < 1e-10 and worst[1] < 1e-10 and worst[2] < 1e-12, worst


def test_bench_smoke_run_gives_every_row_and_the_baselines_agree(tmp_path):
    out = tmp_path / "bench.json"
    cmd = [sys.executable, "-m", "dvf_rt.cli", "bench", "--quick", "--no-pinocchio"]
    subprocess.run(cmd + ["--json", str(out)], check=True, capture_output=True, timeout=300)
    rows = json.loads(out.read_text())["timing"]
    groups = {r["group"] for r in rows}
    assert groups == {
        "se3",
        "dynamics",
        "estimator",
        "reference",
        "step",
        "cycle",
        "simulator",
        "auth",
        "arm",
    }
    for r in rows:
        # each figure a median of repetitions that really timed something: every repetition
        # positive and under a second per call (an untimed row reads 0 or nonsense)
        lo, median, hi = r["ours_ns"][1], r["ours_ns"][0], r["ours_ns"][2]
        assert 0.0 < lo <= median <= hi < 1e9, r
        assert "ratio" in r and r["ratio"][0] > 0.0, r
    # The hand-written baselines compute what the core computes.
    for r in rows:
        if "max_difference" in r:
            assert r["max_difference"] < 5e-12, r
    # The arm's joint command against KDL's unbounded solve: where ours met the motion's twist,
    # both commands give the tool that twist; KDL's leaves the joints' bounds at some states
    # (what the bounds are there for), and ours met most of them in full.
    command = next(r for r in rows if r["group"] == "arm" and "task_difference" in r)
    assert command["task_difference"] < 1e-9, command
    assert 0.0 < command["baseline_out_of_bounds"] and command["scaled_fraction"] < 0.5, command
    # The step in its own closed loop: the proxy's step it shares with its baseline was timed
    # and is less than either side.
    looped = next(r for r in rows if r["group"] == "step" and "proxy_ns" in r)
    assert 0.0 < looped["proxy_ns"] < min(looped["ours_ns"][0], looped["base_ns"][0]), looped
    step = next(r for r in rows if r["group"] == "step")
    assert step["limited_fraction"] > 0.1  # the row that names the limits makes them bind
    # SE(3) against the closed forms in numpy; scipy's general expm/logm as context, no goal
    from dvf_rt.bench.report import goal_of
    from dvf_rt.cli.bench import CLOSED_FORMS, SCIPY

    se3_rows = [r for r in rows if r["group"] == "se3"]
    for name, bases in (("exp", {CLOSED_FORMS, SCIPY}), ("log", {CLOSED_FORMS, SCIPY})):
        assert {r["baseline"] for r in se3_rows if r["name"] == name} == bases, name
    assert {r["baseline"] for r in se3_rows if r["name"] == "adjoint"} == {CLOSED_FORMS}
    assert all(goal_of(r) == ("", None) for r in se3_rows if r["baseline"] == SCIPY)


def test_the_authenticated_compute_row_is_judged_on_its_p99():
    """Within 10 % or 1 us of the open bus's p99 is met; a real slowdown is not."""
    from dvf_rt.bench.report import system_lines

    def row(p99_us):
        return {
            "name": "daemon compute time per tick, authenticated (dvf-rt up)",
            "baseline": "the same run on an open bus",
            "compute_us": [4.0, p99_us],
            "base_compute_us": [4.0, 20.0],
        }

    verdicts = [system_lines([row(p)])[0][-1] for p in (19.0, 22.9, 23.1, 40.0)]
    assert [v.endswith("(met)") for v in verdicts] == [True, True, False, False], verdicts


@pytest.mark.parametrize(
    "args, said",
    [
        (["--reps", "0"], "--reps 0: expected >= 1"),
        (["--calls", "50"], "--calls 50: expected >= 100"),
        (["--write", "FILE/bench.md"], "is a file, not a directory"),
        (["--json", "FILE/bench.json"], "is a file, not a directory"),
    ],
)
def test_bench_refuses_its_options_by_name_before_it_measures(args, said, tmp_path):
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    args = [a.replace("FILE", str(blocker)) for a in args]
    cmd = [sys.executable, "-m", "dvf_rt.cli", "bench", "--no-pinocchio", *args]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and said in done.stderr, done.stderr
    assert "C++ suite" not in done.stderr  # refused before any measurement


def test_the_wake_up_rows_are_judged_on_the_median_of_their_turns():
    """Pooled samples let one quiet turn carry a noisy run: the goal (1.2x of cyclictest's p50
    and p99) is judged on the median over the turns of each turn's ratio, and the range of the
    p99 ratio is said."""
    from dvf_rt.bench.report import system_lines

    def row(p99s):
        turns = [[40.0, p, 40.0, 60.0] for p in p99s]  # ours p50, p99, cyclictest p50, p99
        return {
            "name": "daemon wake-up latency at 1 kHz",
            "baseline": "cyclictest",
            "ours_us": [40.0, 60.0, 100.0, 900.0],  # pooled: 1.0x, met either way
            "base_us": [40.0, 60.0, 100.0, 900.0],
            "turns_us": turns,
        }

    met = system_lines([row([60.0, 61.0, 90.0, 59.0, 70.0])])[0]
    assert met[-1].endswith("(met)") and "[0.98, 1.50] (median [range] of 5)" in met[4], met
    missed = system_lines([row([60.0, 80.0, 90.0, 59.0, 75.0])])[0]  # median 75 / 60 = 1.25x
    assert missed[-1].endswith("(NOT met)") and "p99 1.25x" in missed[4], missed


def test_the_end_to_end_row_is_judged_as_a_ratio_to_the_period_batched_round_trip():
    from dvf_rt.bench.report import system_lines

    def row(p50, p99):
        return {
            "name": "end-to-end latency: joint sample out, proxy state that used it back (udpm)",
            "baseline": "batched pong",
            "ours_us": [p50, p99, p99, p99],
            "base_us": [2500.0, 5200.0, 5400.0, 6000.0],
            "bare_us": [400.0, 800.0, 900.0, 1000.0],
        }

    lines = system_lines([row(3000.0, 7000.0), row(3000.0, 8000.0), row(4000.0, 6000.0)])
    assert [v[-1].endswith("(met)") for v in lines] == [True, False, False], lines
    assert "to the bare round trip p50 7.5x" in lines[0][4], lines[0]


def test_the_long_run_row_is_judged_on_its_p99_99_against_the_tick_budget():
    from dvf_rt.bench.report import system_lines

    def row(p9999):
        return {
            "name": "daemon wake-up over a 60-minute run (dvf-rt up)",
            "baseline": "the 1 kHz tick's budget",
            "long_us": [40.0, 70.0, p9999, 120000.0],
            "over_budget": 12,
            "budget_us": 1000.0,
            "ticks": 3600000,
        }

    (met,), (missed,) = system_lines([row(900.0)]), system_lines([row(1100.0)])
    assert met[-1].endswith("(met)") and missed[-1].endswith("(NOT met)")
    assert "max 120.0x; 12 of 3600000 ticks over" in met[4], met


def test_the_batched_pong_answers_every_request_once_per_period(netns):
    """dvf-rt-lcm pong with PERIOD_US, the end-to-end row's baseline, over real udpm between
    real processes: every request answered once, none at once (they wait for the period's
    end, as the daemon's samples do) and none later than a period plus scheduling; the bare
    pong answers at once."""
    code = (
        "import json; from dvf_rt.bench.system import _pong_round_trips; "
        "r = bytes(200); "
        "print(json.dumps([_pong_round_trips(r, 600, p, 1.0) for p in (0, 5000)]))"
    )
    done = subprocess.run(
        netns + [sys.executable, "-c", code], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    bare, batched = (np.array(x) for x in json.loads(done.stdout.strip().splitlines()[-1]))
    assert len(bare) == len(batched) == 1000
    # answered at the period's end: spread over the period, its median near half of it
    assert 1.5e-3 < np.median(batched) < 4.0e-3, np.median(batched)
    assert np.median(bare) < 1.5e-3 < np.percentile(batched, 90)


def test_the_step_harnesses_are_said_to_agree_only_within_ten_percent():
    """The note on the step's two harnesses takes the proxy's shared step out of the closed
    loop's times and says they agree only when that ratio is within 10 % of the batched one."""
    from dvf_rt.cli.bench import notes

    batched = {"group": "step", "name": "DVF step", "baseline": "hand", "limited_fraction": 0.3}
    batched |= {"ratio": [1.45, 1.4, 1.5], "ours_ns": [800.0] * 3, "base_ns": [550.0] * 3}
    looped = {"group": "step", "name": "DVF step in its closed loop", "baseline": "hand"}
    looped |= {"ratio": [1.3, 1.2, 1.4], "base_ns": [700.0] * 3, "proxy_ns": 100.0}

    def said(ours_ns: float) -> str:
        rows = [batched, dict(looped, ours_ns=[ours_ns] * 3)]
        return next(n for n in notes(rows, []) if "timed two ways" in n)

    assert "ratio is 1.50x" in said(1000.0) and "agree to within 10 %" in said(1000.0)
    assert "differ by 26 %" in said(1200.0) and "agree" not in said(1200.0)
