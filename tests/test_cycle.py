"""The real-time cycle shared by simulate, the daemon and replay; its output invariant."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from dvf_rt import core
from dvf_rt.config import DEVICE_START, Scenario
from dvf_rt.device import load_model

S = core.Status
LIMITS = dict(v_max=0.05, w_max=1.0, a_max=2.0, alpha_max=20.0)


def sphere(w=5.0):
    return core.Sphere([0.0, 0.0, 0.0], 0.015, 0.005, w)


def rotation_error(g):
    R = g[:3, :3]
    return np.abs(R.T @ R - np.eye(3)).max()


@pytest.mark.parametrize("delay", [0.0, 0.007])
def test_ticking_the_cycle_reproduces_simulate_bit_for_bit(delay):
    """The same inputs and timing give the same outputs: simulate is a plant around it."""
    s = sphere(40.0)
    g0 = Scenario().initial_pose()
    cfg = core.ControllerConfig(k_p=20.0, feedforward="dft", **LIMITS)
    hand = core.WrenchProfile("sinusoid", axis=[1.0, 0.0, 0.0])
    run = core.simulate(s, duration=0.5, transport_delay=delay, g0=g0, controller=cfg, wrench=hand)
    cycle = core.RtCycle(s, g0, controller=cfg, transport_delay=delay)
    F_world = hand.samples(0.5, 1000.0)
    for k in range(len(run["t"])):
        F_T = core.body_wrench(cycle.pose, F_world[k])
        out = cycle.update(F_T=F_T)
        assert np.array_equal(out.X_WT, run["X_WT"][k])
        assert np.array_equal(out.V_cmd_T, run["V_cmd"][k])
        assert run["status"][k] & out.status == out.status


def test_cycle_with_the_device_reproduces_simulate():
    s = sphere()
    omni = load_model()
    g0 = Scenario().initial_pose()
    hand = core.WrenchProfile("sinusoid", force=0.1, moment=0.002)
    run = core.simulate(
        s, duration=0.3, g0=g0, wrench=hand, device=omni, device_q0=DEVICE_START, seed=0
    )
    # The same device and hand outside the cycle: its encoder readings are the cycle's input.
    device = core.VirtualDevice(omni, DEVICE_START, seed=0)
    cycle = core.RtCycle(s, g0, device=omni)
    start = device.stylus_pose()[:3, 3]
    profile = core.WrenchProfile("sinusoid", force=0.1, moment=0.002)
    F_world = profile.samples(0.3, 1000.0)
    for k in range(len(run["t"])):
        stylus = device.stylus_pose()
        F = F_world[k].copy()
        F[3:] -= 2.0 * (stylus[:3, 3] - start)  # the operator's arm, as in simulate
        device.step(core.body_wrench(stylus, F))
        out = cycle.update(q=device.measured(), t_q=device.time)
        assert np.array_equal(out.V_cmd_T, run["V_cmd"][k])
        assert np.array_equal(out.F_T, run["F_T"][k])


# ---- The invariant: every output finite, the command within the limits -------------------


def check_invariant(out, prev_cmd, cfg, T):
    V = out.V_cmd_T
    assert np.all(np.isfinite(V))
    assert np.linalg.norm(V[:3]) <= cfg.w_max * (1 + 1e-9)
    assert np.linalg.norm(V[3:]) <= cfg.v_max * (1 + 1e-9)
    dV = V - prev_cmd
    assert np.linalg.norm(dV[:3]) <= cfg.alpha_max * T * (1 + 1e-9) + 1e-15
    assert np.linalg.norm(dV[3:]) <= cfg.a_max * T * (1 + 1e-9) + 1e-15
    for name in ("X_WT", "F_T", "X_WD", "V_WD", "V_law_T"):
        assert np.all(np.isfinite(getattr(out, name))), name
    terms = out.terms
    for name in ("V_adm", "V_fb", "V_ff", "log_e"):
        assert np.all(np.isfinite(getattr(terms, name))), name
    assert np.isfinite(terms.e_p) and np.isfinite(terms.e_r)
    assert np.all(np.isfinite(out.estimate.F_S)) and np.all(np.isfinite(out.estimate.F_B))
    assert rotation_error(out.X_WT) < 1e-9


BAD = [np.nan, np.inf, -np.inf, 1e300, -1e300, 1e161]
wrench_inputs = st.one_of(
    st.just("normal"),
    st.tuples(st.integers(0, 5), st.sampled_from(BAD)),
    st.floats(-1e6, 1e6, allow_nan=False),
)


def wrench_from(kind, k):
    F = 0.1 * np.array([0.0, 0.0, 0.5, np.sin(k * 1e-2), np.cos(k * 1e-2), 0.2])
    if isinstance(kind, tuple):
        F[kind[0]] = kind[1]
    elif isinstance(kind, float):
        F = F * kind
    return F


@given(st.lists(wrench_inputs, min_size=50, max_size=300), st.sampled_from([0.0, 0.005]))
def test_invariant_holds_for_any_manual_wrench(inputs, delay):
    cfg = core.ControllerConfig(k_p=20.0, **LIMITS)
    cycle = core.RtCycle(
        sphere(40.0), Scenario().initial_pose(), controller=cfg, transport_delay=delay
    )
    prev = np.zeros(6)
    for k, kind in enumerate(inputs):
        out = cycle.update(F_T=wrench_from(kind, k))
        check_invariant(out, prev, cfg, 0.005)
        prev = out.V_cmd_T


joint_inputs = st.one_of(
    st.just("normal"),
    st.just("none"),
    st.just("backwards"),
    st.just("duplicate"),
    st.just("jump"),
    st.floats(0.001, 0.2),  # a gap [s]
    st.tuples(st.integers(0, 5), st.sampled_from(BAD)),
    st.tuples(st.just("time"), st.sampled_from(BAD)),
)


@given(st.lists(joint_inputs, min_size=80, max_size=250))
def test_invariant_holds_for_any_joint_stream(inputs):
    """Non-finite, huge, out-of-order, duplicated and jumping samples, and gaps."""
    omni = load_model()
    cfg = core.ControllerConfig(k_p=10.0, **LIMITS)
    cycle = core.RtCycle(sphere(), Scenario().initial_pose(), controller=cfg, device=omni)
    t_q, prev = 0.0, np.zeros(6)
    for k, kind in enumerate(inputs):
        q = DEVICE_START + 0.05 * np.sin(1e-2 * k) * np.array([1, 1, 1, 0, 1, 0])
        t = t_q + 1e-3
        if kind == "none":
            out = cycle.update()
        else:
            if kind == "normal":
                pass
            elif kind == "backwards":
                t = t_q - 5e-3
            elif kind == "duplicate":
                t = t_q
            elif kind == "jump":
                q = q + 0.5
            elif isinstance(kind, float):
                t = t_q + kind
            elif kind[0] == "time":
                t = kind[1]
            else:
                q[kind[0]] = kind[1]
            out = cycle.update(q=q, t_q=t)
            if np.isfinite(t) and t > t_q:
                t_q = t
        check_invariant(out, prev, cfg, 0.005)
        prev = out.V_cmd_T


def test_hold_ramps_the_command_to_zero_within_the_acceleration_limit():
    cfg = core.ControllerConfig(k_p=20.0, **LIMITS)
    cycle = core.RtCycle(sphere(40.0), Scenario().initial_pose(), controller=cfg)
    for k in range(300):
        cycle.update(F_T=wrench_from("normal", k))
    cycle.hold = True
    prev, speeds = cycle.update().V_cmd_T, []
    for _ in range(400):
        out = cycle.update()
        check_invariant(out, prev, cfg, 0.005)
        assert out.status & S.HOLD
        prev = out.V_cmd_T
        speeds.append(np.linalg.norm(prev))
    assert speeds[-1] == 0.0
    assert np.all(np.diff(speeds) <= 1e-15)  # never speeds up
    pose = cycle.pose
    cycle.update()
    np.testing.assert_array_equal(cycle.pose, pose)  # at rest: the proxy holds its pose


# ---- The classes of the issue, each as a user would meet them ------------------------------


class NanSurface(core.Surface):
    def value(self, x, t):
        return float("nan")


def test_non_finite_reference_gives_the_stop_ramp_not_nan():
    ctrl = core.Controller(core.ControllerConfig(**LIMITS))
    g = np.eye(4)
    ctrl.update(g, g, np.zeros(6), None, np.zeros(6), 0.005)  # the previous command: at rest
    huge = ctrl.update(g, g, np.full(6, 1e308), None, np.zeros(6), 0.005)
    assert huge.status & S.SPEED_LIMITED and np.all(np.isfinite(huge.V_cmd))
    # NaN cannot come in through the bindings' checks; it does from a reference source, so
    # go through a cycle on a Python surface whose value is NaN.
    cycle = core.RtCycle(NanSurface(), np.eye(4), controller=core.ControllerConfig(**LIMITS))
    for _ in range(20):
        out_c = cycle.update()
        assert out_c.status & S.UNSAFE_COMMAND or out_c.status & S.NOT_CONVERGED
        assert np.all(np.isfinite(out_c.V_cmd_T)) and np.all(np.isfinite(out_c.X_WD))


def test_huge_pose_error_is_limited_and_flagged():
    ctrl = core.Controller(core.ControllerConfig(k_p=10.0, v_max=0.05, a_max=0.0, alpha_max=0.0))
    g = np.eye(4)
    g[:3, 3] = [1e160, -1e160, 1e160]
    out = ctrl.update(g, np.eye(4), np.zeros(6), None, np.zeros(6), 0.005)
    assert out.status & S.SPEED_LIMITED
    assert np.linalg.norm(out.V_cmd[3:]) == pytest.approx(0.05, rel=1e-12)


@pytest.mark.parametrize("dt", [np.nan, np.inf, -1e-3, 0.0])
def test_proxy_refuses_a_bad_time_step(dt):
    g0 = Scenario().initial_pose()
    proxy = core.Proxy(g0)
    assert proxy.step([0.1, 0.0, 0.0, 0.01, 0.0, 0.0], dt) & S.BAD_TIMING
    np.testing.assert_array_equal(proxy.pose, g0)
    with pytest.raises(ValueError, match="Proxy.step: V_b: entry 0 is nan"):
        proxy.step([np.nan, 0, 0, 0, 0, 0], 1e-3)  # the Python tier; the loop holds instead


def test_negative_dt_during_a_blend_changes_nothing():
    cfg = core.ControllerConfig(k_p=5.0, feedforward="none")
    ctrl = core.Controller(cfg)
    g = np.eye(4)
    g[:3, 3] = [0.01, 0.0, 0.0]
    first = ctrl.update(g, np.eye(4), np.zeros(6), None, np.zeros(6), 0.005).V_cmd
    ctrl.configure(core.ControllerConfig(k_p=30.0, feedforward="none"))
    for _ in range(50):
        out = ctrl.update(g, np.eye(4), np.zeros(6), None, np.zeros(6), -0.005)
        assert out.status & S.BAD_TIMING
        np.testing.assert_array_equal(out.V_cmd, first)


@pytest.mark.parametrize("k_p, k_r, rate", [(400.0, 1.0, 200.0), (100.0, 4.0, 200.0)])
def test_gains_the_discrete_loop_cannot_run_are_rejected_at_set_up(k_p, k_r, rate):
    cfg = core.ControllerConfig(k_p=k_p, k_r=k_r)
    with pytest.raises(ValueError, match=r"k_p max\(k_r, 1\) T must be < 2"):
        core.simulate(sphere(), duration=0.1, control_rate=rate, controller=cfg)
    with pytest.raises(ValueError, match="must be < 2"):
        core.RtCycle(sphere(), np.eye(4), controller=cfg, control_rate=rate)
    with pytest.raises(ValueError, match="must be < 2"):
        core.Controller(cfg, period=1.0 / rate)
    ok = core.RtCycle(sphere(), np.eye(4), controller=core.ControllerConfig(k_p=10.0))
    assert not ok.configure(cfg)  # refused at run time, the old one kept
    assert ok.controller.k_p == 10.0
    assert cfg.problem(period=1.0 / rate) is not None


@pytest.mark.parametrize("k_p", [-1.0, 0.0, np.nan, np.inf])
def test_feedback_twist_rejects_bad_gains(k_p):
    with pytest.raises(ValueError, match="k_p and k_r must be finite and > 0"):
        core.feedback_twist("logarithmic", k_p, 1.0, np.eye(4), np.eye(4))


def test_curve_search_at_a_non_finite_time_holds_the_reference():
    search = core.CurveSearch(core.CircleCurve([0, 0, 0], [0, 0, 1], 0.02, 0.005, 5.0))
    g = np.eye(4)
    g[:3, 3] = [0.02, 0.001, 0.0]
    good = search.update(g, 0.1)
    held = search.update(g, np.nan)
    assert held.status & S.BAD_INPUT
    np.testing.assert_array_equal(held.X_WD, good.X_WD)


def test_python_surface_that_raises_is_reported_after_the_call():
    class Broken(core.Surface):
        def value(self, x, t):
            raise ZeroDivisionError("no surface here")

    with pytest.raises(
        RuntimeError, match="Surface.value raised: ZeroDivisionError: no surface here"
    ):
        core.SurfaceTracker(Broken()).update(np.eye(4), 0.0)
    with pytest.raises(RuntimeError, match="no surface here"):
        core.simulate(Broken(), duration=0.01)


def test_default_configuration_has_limits():
    cfg = core.ControllerConfig()
    assert min(cfg.v_max, cfg.w_max, cfg.a_max, cfg.alpha_max) > 0


def test_a_frozen_measured_environment_is_the_taylor_state_at_the_freeze_and_still():
    """freeze(until): before it the sphere is extrapolated by its Taylor polynomial; after
    it, it stays where that polynomial puts it at `until`, with V_d = 0, at any later time,
    until the next state (numpy's polynomial as the oracle)."""
    r, dr, ddr, t_env, h = 0.015, 0.02, -0.5, 1.0, 0.05
    env = core.MeasuredEnvironment()
    assert env.set_state("sphere", t_env, [0, 0, 0, r], [0, 0, 0, dr], [0, 0, 0, ddr])
    g = np.eye(4)
    g[:3, 3] = [0.003, -0.002, 0.02]

    def radius(t):
        return np.polynomial.Polynomial([r, dr, ddr / 2])(t - t_env)

    for t in (t_env + 0.03, t_env + h + 1e-3):  # not frozen: extrapolated, even past h
        g_d, V_d, _ = env.reference(g, t)
        assert abs(np.linalg.norm(g_d[:3, 3]) - radius(t)) < 1e-12
        assert np.linalg.norm(V_d) > 1e-3 and not env.frozen
    env.freeze(t_env + h)
    env.freeze(t_env + 2 * h)  # once frozen, it stays where the first freeze put it
    for t in (t_env + h + 1e-3, t_env + 0.2, t_env + 5.0):
        g_d, V_d, _ = env.reference(g, t)
        assert abs(np.linalg.norm(g_d[:3, 3]) - radius(t_env + h)) < 1e-12
        assert np.linalg.norm(V_d) == 0.0 and env.frozen
    assert env.set_state("sphere", t_env + 5.0, [0, 0, 0, r], [0, 0, 0, dr], [0, 0, 0, 0.0])
    g_d, V_d, _ = env.reference(g, t_env + 5.01)
    assert not env.frozen and abs(np.linalg.norm(g_d[:3, 3]) - (r + dr * 0.01)) < 1e-12
    with pytest.raises(ValueError, match="expected a finite time"):
        env.freeze(float("nan"))


@pytest.mark.parametrize(
    "kind, params, tool, foot",
    [
        ("sphere", [0, 0, 0, 0.015], [0, 0, 0.03], [0, 0, 0.015 + 0.012]),
        ("circle", [0, 0, 0, 0, 0, 2.0, 0.02], [0.03, 0, 0], [0.02 + 0.012, 0, 0]),
        ("plane", [0, 0, 0.01, 0, 3.0, 4.0], [0, 0.012, 0.026], [0, 0.0072, 0.0196]),
        ("ellipsoid", [0, 0, 0, 0.02, 0.016, 0.015, 1, 0, 0, 0], [0, 0, 0.03], [0, 0, 0.027]),
    ],
)
def test_a_retract_freezes_the_constraint_offset_along_its_normal(kind, params, tool, foot):
    """freeze(until, standoff): the constraint where the state put it at `until`, offset by
    the 12 mm stand-off along its normal: the reference for a tool over it is the foot point
    on the sphere or circle grown by it, on the ellipsoid's grown semi-axes, or on the plane
    moved along its unit normal (0, 0.6, 0.8) (the feet by hand)."""
    env = core.MeasuredEnvironment()
    n = len(params)
    assert env.set_state(kind, 1.0, params, [0.0] * n, [0.0] * n)
    env.freeze(1.05, 0.012)
    g = np.eye(4)
    g[:3, 3] = tool
    g_d, V_d, _ = env.reference(g, 2.0)
    np.testing.assert_allclose(g_d[:3, 3], foot, rtol=0, atol=1e-12)
    assert np.linalg.norm(V_d) == 0.0
    with pytest.raises(ValueError, match="expected a finite length"):
        core.MeasuredEnvironment().freeze(1.0, float("inf"))


def test_measured_environment_switches_kinds_and_its_circle_is_the_closed_form():
    from dvf_rt.peers.environment import CircleProfile

    profile = CircleProfile(
        center=(0.01, 0.0, 0.0), normal=(0.2, 0.1, 1.0), r0=0.02, dr=0.004, w=8.0
    )
    closed = core.CircleCurve([0.01, 0.0, 0.0], [0.2, 0.1, 1.0], 0.02, 0.004, 8.0)
    env = core.MeasuredEnvironment()
    g = np.eye(4)
    g[:3, 3] = [0.03, 0.004, 0.001]
    for t in (0.0, 0.1, 0.25):
        state = profile.state(t)
        state["t_env"] = 0.0  # the circle at t, seen at the new cycle's first tick
        assert env.set_state(**state)
        assert env.kind == "circle"
        cycle = core.RtCycle(env, g, controller=core.ControllerConfig(feedforward="none"))
        out = cycle.update()
        ref = core.CurveSearch(closed).update(g, t)
        np.testing.assert_allclose(out.X_WD, ref.X_WD, atol=1e-12)
        np.testing.assert_allclose(out.V_WD, ref.V_WD, atol=1e-6)
    assert env.set_state(**core.Sphere([0, 0, 0], 0.015, 0.005, 5.0).state(0.3))
    assert env.kind == "sphere"
    with pytest.raises(ValueError, match=r"a circle takes 7 values, got shape \(6,\)"):
        env.set_state("circle", 0.0, [0.0] * 6)
