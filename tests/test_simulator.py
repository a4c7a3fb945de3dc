"""The closed-loop simulator: paper trends, timing, determinism, scripted wrenches."""

import numpy as np
import pytest

from dvf_rt import core
from dvf_rt.config import Scenario
from dvf_rt.metrics import summary, tte


def sphere_tte(w, feedforward, **kw):
    s = Scenario(w=w, feedforward=feedforward, duration=4.0, hand="script", **kw)
    return summary(s.run(), settle=s.settle)["TTE"]


def test_feedforward_ranking_at_40_rad_s():
    # Fig. 5 / the claim: TTE(dft) < TTE(dc) < TTE(none) at 40 rad/s
    none, dc, dft = (sphere_tte(40.0, m) for m in ("none", "dc", "dft"))
    assert dft < dc < none
    assert dft < 0.2 * dc  # the forecast removes most of the sample-and-hold lag


def test_tte_without_feedforward_grows_with_frequency():
    values = [sphere_tte(w, "none") for w in (2.0, 5.0, 10.0, 20.0, 40.0)]
    assert all(b > a for a, b in zip(values, values[1:])), values


def test_dft_compensates_transport_delay():
    dc = sphere_tte(20.0, "dc", transport_delay=0.01)
    dft = sphere_tte(20.0, "dft", transport_delay=0.01)
    assert dft < 0.5 * dc


@pytest.mark.parametrize("delay", [0.005, 0.010])
def test_forecast_over_commands_in_flight_cancels_the_delay(delay):
    """At 40 rad/s, k_p 20, through the device: the forecast carries the proxy through the
    commands still in the delay line (a Smith predictor), so the delay costs almost nothing
    (0.029 mm without it; before this forecast 0.12 mm at 5 ms, 0.27 mm at 10 ms)."""

    def tte_at(d):
        s = Scenario(w=40.0, k_p=20.0, feedforward="dft", duration=4.0, transport_delay=d)
        return summary(s.run(), settle=s.settle)["TTE"]

    assert tte_at(delay) < 0.04e-3
    assert tte_at(delay) < 1.1 * tte_at(0.0)


def test_command_is_the_sum_of_its_parts_and_delayed():
    s = Scenario(duration=1.0, transport_delay=0.012, hand="script")
    run = s.run()
    parts = run["V_adm"] + run["V_fb"] + run["V_ff"]
    # the command computed at control step j (every 5 haptic steps) is applied 12 steps later
    for k in range(0, 900, 5):
        np.testing.assert_allclose(run["V_cmd"][k + 12], parts[k], atol=1e-15)
    assert np.all(run["V_cmd"][:12] == 0)


@pytest.mark.parametrize("hand", ["script", "device"])
def test_runs_are_deterministic_for_a_seed(hand):
    a = Scenario(duration=1.0, wrench="noise", seed=3, hand=hand).run()
    b = Scenario(duration=1.0, wrench="noise", seed=3, hand=hand).run()
    c = Scenario(duration=1.0, wrench="noise", seed=4, hand=hand).run()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    assert not np.array_equal(a["F_T"], c["F_T"])
    assert not np.array_equal(a["F_hand_T"], c["F_hand_T"])


@pytest.mark.parametrize("kind", ["constant", "sinusoid", "figure8", "pivot", "noise"])
def test_wrench_intensities_scale_the_amplitude(kind):
    rms = {}
    for level in ("low", "medium", "high"):
        F = core.WrenchProfile(kind, level, seed=1).samples(20.0, 1000.0)
        rms[level] = np.sqrt(np.mean(np.sum(F**2, axis=1)))
    assert rms["low"] > 0
    assert rms["medium"] == pytest.approx(2 * rms["low"], rel=1e-9 if kind != "noise" else 1e-12)
    assert rms["high"] == pytest.approx(2 * rms["medium"], rel=1e-9 if kind != "noise" else 1e-12)


def test_profile_shapes():
    g_d = np.eye(4)
    g_d[:3, :3] = core.so3_exp([0.3, 0.2, 0.1])
    F = core.WrenchProfile("figure8", force=0.1).samples(4.0, 1000.0, g_d)
    np.testing.assert_allclose(F[:, 3:] @ g_d[:3, 2], 0, atol=1e-16)  # in the tangent plane
    np.testing.assert_array_equal(F[:, :3], 0)
    P = core.WrenchProfile("pivot", axis=[0, 1.0, 0], moment=0.5).samples(2.0, 1000.0)
    np.testing.assert_array_equal(P[:, 3:], 0)
    np.testing.assert_array_equal(P[:, [0, 2]], 0)
    # band-limited noise: standard deviation near the amplitude, no power far above cutoff
    N = core.WrenchProfile("noise", force=0.1, moment=0.5, noise_cutoff=2.0, seed=7).samples(
        200.0, 1000.0
    )
    assert N[:, 3:].std() == pytest.approx(0.1, rel=0.15)
    assert N[:, :3].std() == pytest.approx(0.5, rel=0.15)
    spectrum = np.abs(np.fft.rfft(N[:, 3] - N[:, 3].mean())) ** 2
    freqs = np.fft.rfftfreq(len(N), 1e-3)
    assert spectrum[freqs > 50].sum() < 1e-3 * spectrum.sum()


def test_hand_through_the_virtual_device_and_estimator():
    s = Scenario(
        duration=4.0, hand="device", estimator="sg", wrench="sinusoid", axis=(0.0, 1.0, 0.0)
    )
    run = s.run()
    # the controller sees the hand's wrench through eq. 29, 100 ms late (the filter's delay)
    d = 100
    est, true = run["F_T"][1500:, 3:], run["F_hand_T"][1500 - d : -d, 3:]
    rel = np.sqrt(np.mean(np.sum((est - true) ** 2, 1)) / np.mean(np.sum(true**2, 1)))
    assert rel < 0.1
    assert tte(run["e_p"][run["t"] > 1]) < 1e-5
    direct = Scenario(duration=4.0, hand="script", wrench="sinusoid", axis=(0.0, 1.0, 0.0)).run()
    assert np.abs(direct["F_T"] - direct["F_hand_T"]).max() == 0
    with pytest.raises(ValueError, match="hand 'glove' is not one of device, script"):
        Scenario(hand="glove").run()


def test_device_workspace_mapping_rotation_and_scale():
    from dvf_rt.config import DEVICE_START
    from dvf_rt.device import load_model

    omni = load_model()
    sphere = core.Sphere([0, 0, 0.0], 0.015)
    g0 = np.eye(4)
    g0[2, 3] = 0.015
    hand = core.WrenchProfile("constant", axis=[0.0, 1.0, 0.0], force=0.05)

    def run(**kw):
        return core.simulate(
            sphere, duration=0.5, g0=g0, wrench=hand, device=omni, device_q0=DEVICE_START, **kw
        )

    base = run()
    doubled = run(force_scale=2.0)
    # identical device runs up to the first control cycle that sees a non-zero estimate
    k = int(np.argmax(np.linalg.norm(base["F_T"], axis=1) > 0))
    assert k > 0
    np.testing.assert_allclose(doubled["F_T"][k], 2 * base["F_T"][k], rtol=1e-12)
    quarter = core.so3_exp([0.0, 0.0, np.pi / 2])  # device y is proxy -x
    turned = run(device_to_proxy=quarter)
    R = base["X_WT"][k, :3, :3]  # the proxy's frame is the same at that instant
    world = R @ base["F_T"][k, 3:]
    np.testing.assert_allclose(R @ turned["F_T"][k, 3:], quarter @ world, atol=1e-15)
    with pytest.raises(ValueError, match="device_to_proxy: not a rotation"):
        run(device_to_proxy=2 * np.eye(3))


def test_curve_environment_is_tracked():
    circle = core.CircleCurve([0, 0, 0.0], [0, 0, 1.0], 0.02, 0.004, 10.0)
    g0 = circle.pose(0.3, 0.0)
    run = core.simulate(
        circle,
        duration=2.0,
        g0=g0,
        controller=core.ControllerConfig(feedforward="dft"),
        wrench=core.WrenchProfile("sinusoid", axis=[0, 1.0, 0]),
    )
    assert tte(run["e_p"][run["t"] > 0.5]) < 1e-4
    # the tangent force moved the proxy along the circle
    angles = np.unwrap(np.arctan2(run["X_WT"][:, 1, 3], run["X_WT"][:, 0, 3]))
    assert np.ptp(angles) > 0.1


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"control_rate": 300.0}, "must be a whole multiple of control_rate"),
        ({"duration": -1.0}, "duration must be > 0"),
        ({"transport_delay": 0.0005}, "transport_delay must be >= 0 .s. and a whole number"),
    ],
)
def test_bad_sim_config_raises(kwargs, message):
    with pytest.raises(ValueError, match=message):
        core.simulate(core.Sphere([0, 0, 0.0], 0.015), **kwargs)


def test_bad_environment_raises():
    with pytest.raises(ValueError, match=r"environment \(a Surface, a Curve or a 4x4 pose\)"):
        core.simulate("sphere")


def test_sim_cli_writes_metrics_and_png(tmp_path):
    import subprocess
    import sys

    png = tmp_path / "run.png"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "dvf_rt.cli",
            "sim",
            "--duration",
            "2",
            "--w",
            "20",
            "--out",
            str(png),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert "TTE" in done.stdout and "RTE" in done.stdout and "TFI" in done.stdout
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    bad = subprocess.run(
        [sys.executable, "-m", "dvf_rt.cli", "sim", "--feedforward", "x"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode == 2 and "--feedforward x: 'x' is not one of" in bad.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["--settle", "nan"], "--settle nan: expected a finite time >= 0"),
        (["--duration", "0.5", "--settle", "1"], "--settle 1: .* shorter than --duration 0.5"),
        (["--duration", "-1"], "--duration -1: must be > 0"),
        (["--w", "nan"], r"--w nan: must be finite \[rad/s\]"),
        (["--dr", "0.02"], r"--dr 0.02: must be finite with \|dr\| < r0"),
        (["--force", "-1"], r"--force -1: must be finite and >= 0 \[N\]"),
        (["--k-p", "-3"], "--k-p -3: must be finite and > 0"),
        (["--k-p", "1e300"], r"k_p max\(k_r, 1\) T must be < 2"),
        (["--v-max", "-1"], "limits v_max"),
    ],
)
def test_sim_cli_never_exits_0_with_nan_metrics(args, message):
    import re
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "dvf_rt.cli", "sim", *args],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2, done.stdout
    assert re.search(message, done.stderr), done.stderr
    assert "TTE" not in done.stdout


def test_sim_cli_settles_a_short_run_over_half_its_duration(tmp_path):
    """--duration shorter than twice the default settle: the metrics leave out its first half
    instead of refusing the run."""
    import subprocess
    import sys

    png = tmp_path / "x.png"
    done = subprocess.run(
        [sys.executable, "-m", "dvf_rt.cli", "sim", "--duration", "1", "--out", str(png)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert "(after 0.5 s)" in done.stdout, done.stdout


def test_environment_seen_as_sampled_state_tracks_as_the_closed_form():
    """The daemon's view (states at 1 kHz, extrapolated) against the closed form."""
    sc = Scenario(w=40.0, k_p=20.0, duration=3.0, hand="script")
    kw = dict(duration=3.0, g0=sc.initial_pose(), controller=sc.controller(), wrench=sc.profile())
    closed = summary(core.simulate(sc.sphere(), **kw), settle=1.0)["TTE"]
    # The forecast extrapolates the states' cubic model h = T/2 + one sample period ahead, its
    # third derivative from two states dt = 1/rate apart: its radius is off by at most
    # dr w^4 h^3 (h/24 + dt/6) and its rate by dr w^4 h^2 (h/6 + dt/2), which acts over a
    # period T (docs/math.md). The error this adds (in quadrature) stays within that.
    T = 1.0 / sc.control_rate
    for rate in (1000.0, 100.0):
        measured = summary(core.simulate(sc.sphere(), environment_rate=rate, **kw), settle=1.0)[
            "TTE"
        ]
        h, dt = 0.5 * T + 1.0 / rate, 1.0 / rate
        w4 = sc.dr * sc.w**4
        allowed = w4 * h**3 * (h / 24 + dt / 6) + w4 * h**2 * (h / 6 + dt / 2) * T
        assert np.sqrt(max(measured**2 - closed**2, 0.0)) < allowed, (rate, measured, closed)
    with pytest.raises(ValueError, match="environment_rate needs a closed-form environment"):
        core.simulate(np.eye(4), environment_rate=100.0, duration=0.1)


def test_the_operator_arm_pulls_the_stylus_back_to_its_start():
    """core.OperatorArm, which simulate and dvf-rt device push the stylus through, against
    the spring written out: F - (0, k (p - p0)), then (R^T m, R^T f)."""
    p0 = np.array([0.01, -0.02, 0.03])
    arm = core.OperatorArm(p0, stiffness=3.0)
    X_WS = np.eye(4)
    c, s = np.cos(0.7), np.sin(0.7)
    X_WS[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    X_WS[:3, 3] = p0 + [0.004, 0.0, -0.002]
    F = np.array([0.1, 0.2, 0.3, 0.5, -0.4, 0.2])
    world = F - np.r_[0, 0, 0, 3.0 * (X_WS[:3, 3] - p0)]
    np.testing.assert_allclose(arm.world_wrench(F, X_WS), world, atol=1e-15)
    R = X_WS[:3, :3]
    np.testing.assert_allclose(
        arm.stylus_wrench(F, X_WS), np.r_[R.T @ world[:3], R.T @ world[3:]], atol=1e-15
    )
    assert core.OperatorArm.DEFAULTS == {"stiffness": core.OperatorArm(p0).stiffness}
    with pytest.raises(ValueError, match="OperatorArm: stiffness must be finite and >= 0"):
        core.OperatorArm(p0, stiffness=-1.0)
