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
    step = next(r for r in rows if r["group"] == "step")
    assert step["limited_fraction"] > 0.1  # the row that names the limits makes them bind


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
