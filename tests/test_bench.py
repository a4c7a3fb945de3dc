"""The benchmark suite's oracle and baselines: the numpy cycle agrees with the core, the
hand-written baselines give the core's outputs, the closed-form V_d is the time derivative of
the reference, and a smoke run of dvf-rt bench produces every row (its timings are not tested:
speed is measured in benchmarks, never in tests)."""

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.linalg import logm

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


def spatial_rate(g_plus, g_minus, h):
    """V^s = (g' g^-1)^vee by a central difference of the reference in time."""
    D = logm(g_plus @ np.linalg.inv(g_minus)).real / (2 * h)
    return np.r_[D[2, 1], D[0, 2], D[1, 0], D[:3, 3]]


@pytest.mark.parametrize(
    "surface",
    [
        core.Sphere([0.001, -0.002, 0.0], 0.015, 0.005, 40.0),
        core.MovingPlane([0.0, 0.0, 0.01], [0.1, 0.2, 1.0], 0.003, 7.0),
    ],
    ids=["sphere", "plane"],
)
def test_closed_form_V_d_is_the_time_derivative_of_the_reference(surface, rng):
    """The analytic V_d of the closed-form surfaces against a finite difference of g_d(t)
    with the tool held (eq. 12)."""
    for _ in range(20):
        g = core.se3_exp(np.r_[rng.normal(scale=0.5, size=3), rng.normal(scale=0.01, size=3)])
        g[:3, 3] += [0.0, 0.0, 0.02]
        t, h = rng.uniform(0.0, 1.0), 1e-6
        V_d = core.SurfaceTracker(surface).update(g, t).V_d
        g_plus = core.SurfaceTracker(surface).update(g, t + h).g_d
        g_minus = core.SurfaceTracker(surface).update(g, t - h).g_d
        np.testing.assert_allclose(V_d, spatial_rate(g_plus, g_minus, h), atol=1e-7)


def test_bench_smoke_run_gives_every_row_and_the_baselines_agree(tmp_path):
    out = tmp_path / "bench.json"
    cmd = [sys.executable, "-m", "dvf_rt.cli", "bench", "--quick", "--no-pinocchio"]
    subprocess.run(cmd + ["--json", str(out)], check=True, capture_output=True, timeout=300)
    rows = json.loads(out.read_text())["timing"]
    groups = {r["group"] for r in rows}
    assert groups == {"se3", "dynamics", "estimator", "reference", "step", "cycle", "simulator"}
    for r in rows:
        assert r["ours_ns"][1] <= r["ours_ns"][0] <= r["ours_ns"][2], r
        assert "ratio" in r and r["ratio"][0] > 0.0, r
    # The hand-written baselines compute what the core computes.
    for r in rows:
        if "max_difference" in r:
            assert r["max_difference"] < 5e-12, r
    step = next(r for r in rows if r["group"] == "step")
    assert step["limited_fraction"] > 0.1  # the row that names the limits makes them bind
