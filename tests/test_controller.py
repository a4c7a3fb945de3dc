"""The DVF controller and the proxy (eqs. 19-28, Table 2)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dvf_rt import core

RNG_SEED = 20261212
# The bare law of the paper: the safety limits (on by default) switched off.
NO_LIMITS = dict(v_max=0.0, w_max=0.0, a_max=0.0, alpha_max=0.0)


def pose(psi, p):
    g = np.eye(4)
    g[:3, :3] = Rotation.from_rotvec(psi).as_matrix()
    g[:3, 3] = p
    return g


def settle_run(g0, k_p, k_r, law="logarithmic", rate=10000.0, duration=0.5, g_d=None):
    """No manual force, fixed reference, continuous-like proxy (10 kHz)."""
    return core.simulate(
        np.eye(4) if g_d is None else g_d,
        duration=duration,
        haptic_rate=rate,
        control_rate=rate,
        g0=g0,
        controller=core.ControllerConfig(
            k_p=k_p, k_r=k_r, feedforward="none", law=law, **NO_LIMITS
        ),
        wrench=core.WrenchProfile("none"),
    )


@pytest.mark.parametrize("k_r", [0.5, 1.0, 4.0])
def test_rotation_error_decays_exponentially(k_r):
    # eq. 26: psi(t) = psi(0) exp(-k_p k_r t); the discrete proxy gives (1 - k_p k_r dt)^k.
    psi0 = np.array([0.4, -0.3, 0.5])
    k_p, dt = 4.0, 1e-4
    run = settle_run(pose(psi0, [0.01, -0.02, 0.005]), k_p, k_r)
    k = np.arange(len(run["t"]))
    discrete = psi0[None] * (1 - k_p * k_r * dt) ** k[:, None]
    np.testing.assert_allclose(run["log_e"][:, :3], discrete, rtol=0, atol=1e-12)
    continuous = psi0[None] * np.exp(-k_p * k_r * run["t"])[:, None]
    np.testing.assert_allclose(
        run["log_e"][:, :3], continuous, rtol=0, atol=k_p * k_r * dt * np.linalg.norm(psi0)
    )


@pytest.mark.parametrize("k_r", [0.25, 1.0, 4.0])
def test_translation_lyapunov_function_decreases(k_r):
    # eq. 27: W = |q|^2 / 2 decreases for |psi| < 1.
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(5):
        psi0 = rng.uniform(-0.55, 0.55, 3)
        run = settle_run(pose(psi0, rng.uniform(-0.03, 0.03, 3)), 5.0, k_r)
        W = 0.5 * np.sum(run["log_e"][:, 3:] ** 2, axis=1)
        assert np.all(np.diff(W) < 0)
        assert W[-1] < 0.05 * W[0]  # about exp(-2 k_p t) = 7e-3 at t = 0.5 s


def frame_change(h, g):
    return h @ g


def test_laws_2_and_3_are_frame_invariant_law_1_is_not():
    rng = np.random.default_rng(RNG_SEED)
    h = pose(rng.uniform(-1, 1, 3), rng.uniform(-0.2, 0.2, 3))
    g = pose(rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.05, 0.05, 3))
    g_d = pose(rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.05, 0.05, 3))
    for law, invariant in [("separate", False), ("double_geodesic", True), ("logarithmic", True)]:
        a = core.feedback_twist(law, 3.0, 2.0, g, g_d)
        b = core.feedback_twist(law, 3.0, 2.0, h @ g, h @ g_d)
        assert np.allclose(a, b, atol=1e-12) == invariant, law
        # and the closed-loop trajectories: g'(t) = h g(t) exactly when invariant
        run = settle_run(g, 3.0, 2.0, law=law, rate=1000.0, duration=0.3, g_d=g_d)
        moved = settle_run(h @ g, 3.0, 2.0, law=law, rate=1000.0, duration=0.3, g_d=h @ g_d)
        same = np.allclose(np.einsum("ij,njk->nik", h, run["X_WT"]), moved["X_WT"], atol=1e-10)
        assert same == invariant, law


def test_table2_feedback_terms():
    g = pose([0.1, 0.2, -0.1], [0.01, 0.02, 0.03])
    g_d = pose([0.0, 0.1, 0.2], [0.0, -0.01, 0.01])
    psi = core.se3_log(core.se3_inv(g_d) @ g)[:3]
    dp = g[:3, 3] - g_d[:3, 3]
    k_p, k_r = 2.0, 3.0
    np.testing.assert_allclose(
        core.feedback_twist("separate", k_p, k_r, g, g_d), -np.r_[k_p * k_r * psi, k_p * dp]
    )
    np.testing.assert_allclose(
        core.feedback_twist("double_geodesic", k_p, k_r, g, g_d),
        -np.r_[k_p * k_r * psi, k_p * g[:3, :3].T @ dp],
    )
    log_e = core.se3_log(core.se3_inv(g_d) @ g)
    np.testing.assert_allclose(
        core.feedback_twist("logarithmic", k_p, k_r, g, g_d),
        -np.r_[k_p * k_r * log_e[:3], k_p * log_e[3:]],
    )


def sphere_reference(g):
    """Reference on the static sphere r = 15 mm and its allowable screws."""
    ref = core.SurfaceTracker(core.Sphere([0, 0, 0.0], 0.015)).update(g, 0.0)
    return ref.X_WD, ref.screws


def test_admittance_moves_along_preferred_directions_only():
    g = pose([0.2, -0.1, 0.3], [0.004, 0.003, 0.016])
    g_d, S = sphere_reference(g)
    cfg = core.ControllerConfig(c_r=0.2, c_p=0.05, **NO_LIMITS)
    # oracle: C^b = Ad_{g^-1} (sum S S^T) Ad_{g^-1}^T, then K_c (eqs. 16, 18, 19)
    Ad = core.adjoint(np.linalg.inv(g))
    C_b = Ad @ (S.T @ S) @ Ad.T
    K_c = np.diag([0.2] * 3 + [0.05] * 3)
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(10):
        F = rng.normal(size=6)
        terms = core.dvf_law(cfg, g, g_d, np.zeros(6), S, F)
        np.testing.assert_allclose(terms.V_adm, K_c @ C_b @ F, atol=1e-14)
    # a push along the normal through p_d and a tilting moment: no admittance motion
    R_d, p_d = g_d[:3, :3], g_d[:3, 3]
    for F_s in (np.r_[np.cross(p_d, R_d[:, 2]), R_d[:, 2]], np.r_[R_d[:, 0], 0, 0, 0]):
        F_b = core.adjoint(g).T @ F_s  # F^b = Ad*_g F^s
        np.testing.assert_allclose(
            core.dvf_law(cfg, g, g_d, np.zeros(6), S, F_b).V_adm, 0, atol=1e-15
        )


def test_constrained_push_leaves_the_proxy_on_the_reference():
    sphere = core.Sphere([0, 0, 0.0], 0.015)
    g0 = pose([0, 0, 0.0], [0, 0, 0.015])  # on the sphere, shaft along the normal
    run = core.simulate(
        sphere,
        duration=2.0,
        g0=g0,
        controller=core.ControllerConfig(feedforward="none", **NO_LIMITS),
        wrench=core.WrenchProfile("constant", axis=[0, 0, -1.0], intensity="high"),
    )
    assert run["e_p"].max() < 1e-15 and run["e_r"].max() < 1e-15


def test_preferred_force_moves_the_proxy_at_K_c_C_F():
    plane = core.MovingPlane([0, 0, 0.0], [0, 0, 1.0])
    run = core.simulate(
        plane,
        duration=1.0,
        g0=np.eye(4),
        controller=core.ControllerConfig(c_p=0.1, feedforward="none", **NO_LIMITS),
        wrench=core.WrenchProfile("constant", axis=[1.0, 1.0, 0], force=0.1),
    )
    # 0.1 N along (1, 1, 0)/sqrt 2 at c_p = 0.1 m/(s N): 10 mm/s along it
    v = 0.01 * np.array([1.0, 1.0, 0]) / np.sqrt(2)
    np.testing.assert_allclose(run["X_WT"][:, :3, 3], run["t"][:, None] * v[None], atol=1e-15)
    assert run["e_p"].max() < 1e-15


def test_proxy_stays_on_se3_after_a_million_steps():
    proxy = core.Proxy(np.eye(4))
    proxy.run([0.3, -1.1, 0.7, 0.01, 0.02, -0.03], 1e-3, 1_000_000)
    R = proxy.pose[:3, :3]
    assert np.abs(R.T @ R - np.eye(3)).max() < 1e-12
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_array_equal(proxy.pose[3], [0, 0, 0, 1])


def test_proxy_step_is_the_exponential():
    g0 = pose([0.1, 0.2, 0.3], [0.01, 0.0, -0.02])
    V = np.array([0.5, -0.2, 0.1, 0.02, 0.01, 0.03])
    proxy = core.Proxy(g0)
    proxy.step(V, 0.01)
    np.testing.assert_allclose(proxy.pose, g0 @ core.se3_exp(0.01 * V), atol=1e-15)


def test_speed_and_acceleration_limits_keep_the_screw():
    g = pose([0.3, 0.2, 0.1], [0.02, 0.01, 0.0])
    cfg = core.ControllerConfig(
        k_p=50.0, v_max=0.05, w_max=0.5, a_max=0.0, alpha_max=0.0, feedforward="none"
    )
    out = core.Controller(cfg).update(g, np.eye(4), np.zeros(6), None, np.zeros(6), 0.005)
    raw = core.feedback_twist("logarithmic", 50.0, 1.0, g, np.eye(4))
    assert out.status & core.Status.SPEED_LIMITED
    scale = out.V_cmd @ raw / (raw @ raw)
    np.testing.assert_allclose(out.V_cmd, scale * raw, atol=1e-15)  # same direction
    assert np.linalg.norm(out.V_cmd[:3]) <= 0.5 + 1e-12
    assert np.linalg.norm(out.V_cmd[3:]) <= 0.05 + 1e-12

    acc = core.Controller(
        core.ControllerConfig(
            k_p=50.0, a_max=1.0, alpha_max=10.0, v_max=0.0, w_max=0.0, feedforward="none"
        )
    )
    prev = np.zeros(6)
    first = True
    for _ in range(20):
        o = acc.update(g, np.eye(4), np.zeros(6), None, np.zeros(6), 0.005)
        if not first:
            dV = o.V_cmd - prev
            assert np.linalg.norm(dV[3:]) <= 1.0 * 0.005 + 1e-12
            assert np.linalg.norm(dV[:3]) <= 10.0 * 0.005 + 1e-12
        prev, first = o.V_cmd, False


@pytest.mark.parametrize("blend_time, bumpless", [(0.05, True), (0.0, False)])
def test_run_time_change_of_gains_and_mode_has_no_jump(blend_time, bumpless):
    sphere = core.Sphere([0, 0, 0.0], 0.015, 0.005, 20.0)
    tracker = core.SurfaceTracker(sphere)
    proxy = core.Proxy(pose([0, 0.2, 0], [0.001, 0.004, 0.017]))
    ctrl = core.Controller(
        core.ControllerConfig(k_p=5.0, feedforward="none", blend_time=blend_time, **NO_LIMITS)
    )
    dt, steps = 0.005, []
    V_prev = None
    for k in range(120):
        if k == 60:
            assert ctrl.configure(
                core.ControllerConfig(
                    k_p=25.0, k_r=3.0, feedforward="dc", blend_time=blend_time, **NO_LIMITS
                )
            )
        ref = tracker.update(proxy.pose, k * dt)
        out = ctrl.update(proxy.pose, ref.X_WD, ref.V_WD, ref.screws, np.zeros(6), dt)
        if V_prev is not None:
            steps.append(np.linalg.norm(out.V_cmd - V_prev))
        V_prev = out.V_cmd
        proxy.step(out.V_cmd, dt)
    typical = np.median(steps)
    switch = steps[59]  # between cycle 59 and 60
    assert (switch < 5 * typical) == bumpless
    # after the blend the new law alone drives the proxy
    assert not out.status & core.Status.BLENDING


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"k_p": 0.0}, "ControllerConfig: k_p must be finite and > 0"),
        ({"k_r": -1.0}, "k_r must be finite and > 0"),
        ({"c_p": float("nan")}, "c_p must be finite and >= 0"),
        ({"feedforward": "fast"}, "feedforward: 'fast' is not one of dc, dft, none"),
        ({"law": "pid"}, "law: 'pid' is not one of"),
        ({"v_max": -1.0}, "limits v_max"),
    ],
)
def test_bad_controller_config_raises(kwargs, message):
    with pytest.raises(ValueError, match=message):
        core.ControllerConfig(**kwargs)


def test_nan_wrench_is_rejected_at_the_python_boundary():
    ctrl = core.Controller(core.ControllerConfig(feedforward="none"))
    g = pose([0, 0, 0.0], [0, 0, 0.015])
    g_d, S = sphere_reference(g)
    with pytest.raises(ValueError, match="Controller.update: F_T: entry 3 is nan"):
        ctrl.update(g, g_d, np.zeros(6), S, np.r_[0, 0, 0, np.nan, 0, 0], 0.005)
