"""The haptic device: KDL model against the numpy Newton-Euler oracle (dvf_rt.oracle.device),
the wrench estimator of eq. 29 against the virtual device, and its behaviour under bad input."""

import numpy as np
import pytest
from conftest import fd_spatial
from scipy.spatial.transform import Rotation

from dvf_rt import core
from dvf_rt.device import DEFAULT_URDF, load_model
from dvf_rt.oracle.device import chain, fk_frames, kinetic_energy, rne

GRAVITY = np.array([0.0, 0.0, -9.81])
Q_MID = np.array([0.0, 0.7, -1.0, 0.0, 0.5, 0.0])  # a well-conditioned pose


@pytest.fixture(scope="module")
def model():
    return load_model()


@pytest.fixture(scope="module")
def links():
    return chain(DEFAULT_URDF)


def random_q(model, rng):
    return rng.uniform(0.8 * model.lower, 0.8 * model.upper)


def test_model_reads_six_revolute_joints(model):
    assert model.dof == 6
    assert model.joint_names == ["waist", "shoulder", "elbow", "yaw", "pitch", "roll"]
    assert np.all(model.lower < model.upper)


def test_fk_matches_the_oracle(model, links, rng):
    for _ in range(20):
        q = random_q(model, rng)
        np.testing.assert_allclose(model.fk(q), fk_frames(links, q)[-1], atol=1e-14)


def test_spatial_jacobian_by_finite_differences(model, rng):
    for _ in range(10):
        q = random_q(model, rng)
        J = model.jacobian(q)
        for j in range(6):
            col = fd_spatial(lambda s, j=j, q=q: model.fk(q + s * np.eye(6)[j]), 0.0, 1e-6)
            np.testing.assert_allclose(J[:, j], col, atol=1e-8)


def test_dynamics_match_numpy_newton_euler(model, links, rng):
    for _ in range(20):
        q, qd = random_q(model, rng), rng.normal(size=6)
        G = rne(links, q, np.zeros(6), np.zeros(6), GRAVITY)
        Cqd = rne(links, q, qd, np.zeros(6), np.zeros(3))
        M = np.column_stack([rne(links, q, np.zeros(6), e, np.zeros(3)) for e in np.eye(6)])
        np.testing.assert_allclose(model.gravity(q), G, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(model.coriolis(q, qd), Cqd, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(model.mass_matrix(q), M, rtol=1e-9, atol=1e-12)
    assert np.abs(G).max() > 1e-3  # gravity matters: the 'held still' test below is not vacuous


# ---- estimator against the virtual device -------------------------------------------------


def estimate_run(model, run, **kw):
    est = core.WrenchEstimator(model, **kw)
    F, flags = [], 0
    for t, q in zip(run["t"], run["q_meas"]):
        flags |= est.push(t, q)
        F.append(est.estimate(t).F_S)
    return est, np.array(F), flags


def aligned_error(est, F, run, part, settle=1.5):
    """RMS error of the estimate's force (or moment) over the true one's RMS, stylus frame,
    after shifting by the filter's delay."""
    d = int(round(est.delay * 1000))
    ref = run["F_S"][: len(F) - d]
    err = F[d:] - ref
    s = slice(3, 6) if part == "force" else slice(0, 3)
    keep = slice(int(settle * 1000), None)
    return np.sqrt(np.mean(np.sum(err[keep, s] ** 2, 1))) / np.sqrt(
        np.mean(np.sum(ref[keep, s] ** 2, 1))
    )


@pytest.mark.parametrize(
    "kind, axis, part",
    [
        ("sinusoid", [0, 1.0, 0], "force"),
        ("sinusoid", [0, 0, 1.0], "force"),
        ("pivot", [0, 0, 1.0], "moment"),
    ],
)
def test_estimate_recovers_a_smooth_wrench(model, kind, axis, part):
    device = core.VirtualDevice(model, Q_MID, seed=1)
    hand = core.WrenchProfile(kind, "medium", axis=axis, frequency=0.5, moment=0.001)
    run = device.run(hand, 6.0)
    est, F, flags = estimate_run(model, run)
    assert est.counters["out_of_limits"] == 0  # stayed in the workspace
    assert aligned_error(est, F, run, part) < 0.05
    assert est.delay == pytest.approx(0.1)  # 20 samples of 5 ms


def test_downsampling_matches_the_paper_rate(model):
    device = core.VirtualDevice(model, Q_MID, seed=2)
    run = device.run(core.WrenchProfile("sinusoid", axis=[0, 0, 1.0], frequency=0.5), 6.0)
    for ds, window in [(5, 41), (1, 201)]:  # 200 Hz and 1 kHz, the same 200 ms window
        est, F, _ = estimate_run(model, run, downsample=ds, window=window)
        assert aligned_error(est, F, run, "force") < 0.05


@pytest.mark.parametrize("q", [Q_MID, np.array([0.5, 0.2, -0.5, 1.0, -0.8, 2.0])])
def test_device_held_still_gives_near_zero_wrench(model, q):
    device = core.VirtualDevice(model, q, noise=2e-5, seed=3)
    run = device.run(core.WrenchProfile("none"), 2.0)
    np.testing.assert_allclose(run["q"][-1], q, atol=1e-9)  # gravity is compensated
    est, F, _ = estimate_run(model, run)
    assert np.abs(F[500:, 3:]).max() < 2e-3  # N, against 0.1 N of a medium hand
    assert np.abs(F[500:, :3]).max() < 2e-4  # N m


def test_near_a_singularity_the_estimate_is_bounded_and_flagged(model):
    q = Q_MID.copy()
    q[4] = np.pi / 2 - 1e-3  # the gimbal's yaw and roll axes nearly aligned
    device = core.VirtualDevice(model, q, noise=2e-5, seed=4)
    run = device.run(core.WrenchProfile("none"), 1.0)
    est, F, flags = estimate_run(model, run)
    assert flags & core.Status.SINGULAR
    assert np.isfinite(F).all() and np.abs(F).max() < 0.05
    # the undamped solution of J^T F = tau would be far larger
    J = model.jacobian(q)
    assert np.linalg.cond(J) > 1e3


def test_bad_samples_are_rejected_counted_and_flagged(model):
    est = core.WrenchEstimator(model)
    for k in range(300):
        est.push(k * 1e-3, Q_MID)
    nan = Q_MID.copy()
    nan[2] = np.nan
    assert est.push(0.3, nan) & core.Status.REJECTED_SAMPLE
    assert est.push(0.1, Q_MID) & core.Status.REJECTED_SAMPLE  # time went backwards
    outside = Q_MID.copy()
    outside[0] = 3.0
    assert est.push(0.301, outside) & core.Status.REJECTED_SAMPLE
    c = est.counters
    assert (c["non_finite"], c["backwards"], c["out_of_limits"], c["accepted"]) == (1, 1, 1, 300)


def test_estimate_decays_across_a_gap_and_restarts(model):
    device = core.VirtualDevice(model, Q_MID, seed=5)
    run = device.run(core.WrenchProfile("constant", axis=[0, 0, 1.0], force=0.05), 1.0)
    est = core.WrenchEstimator(model, max_gap=0.02, decay_time=0.02)
    for t, q in zip(run["t"], run["q_meas"]):
        est.push(t, q)
    t_last = run["t"][-1]
    F0 = est.estimate(t_last).F_S
    assert np.linalg.norm(F0) > 0.01
    assert not est.estimate(t_last + 0.01).status & core.Status.STALE
    late = est.estimate(t_last + 0.02 + 5 * 0.02)
    assert late.status & core.Status.STALE
    np.testing.assert_allclose(late.F_S, F0 * np.exp(-5), rtol=1e-12)
    assert np.linalg.norm(est.estimate(t_last + 10.0).F_S) < 1e-12
    flags = est.push(t_last + 0.5, run["q_meas"][-1])
    assert flags & core.Status.GAP and est.counters["gaps"] == 1


def test_wrench_maps_to_the_proxy_with_parallel_axes():
    g_s = np.eye(4)
    g_s[:3, :3] = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix()
    g_p = np.eye(4)
    g_p[:3, :3] = Rotation.from_rotvec([-0.1, 0.4, 0.2]).as_matrix()
    F_b = np.array([0.01, 0.0, 0.02, 0.1, -0.2, 0.05])
    out = core.map_wrench_to_proxy(F_b, g_s, g_p)
    # the same world-axis wrench, seen in the proxy's frame
    world = np.r_[g_s[:3, :3] @ F_b[:3], g_s[:3, :3] @ F_b[3:]]
    np.testing.assert_allclose(out, np.r_[g_p[:3, :3].T @ world[:3], g_p[:3, :3].T @ world[3:]])
    np.testing.assert_allclose(core.map_wrench_to_proxy(F_b, g_s, g_p, scale=2.0), 2 * out)


def test_virtual_device_stays_finite_under_an_absurd_wrench(model):
    device = core.VirtualDevice(model, Q_MID)
    run = device.run(core.WrenchProfile("noise", "high", moment=0.5, force=5.0), 2.0)
    assert np.isfinite(run["q"]).all()
    assert np.all(np.abs(np.diff(run["q"], axis=0)) <= model.velocity_limit * 1e-3 + 1e-12)


def test_default_urdf_cites_its_sources():
    text = DEFAULT_URDF.read_text()
    assert "133.35 mm" in text and "Jarillo-Silva" in text
    assert text.count("estimate") >= 12  # every inertial and joint value is marked


def test_bad_device_files_raise(tmp_path):
    with pytest.raises(ValueError, match="cannot read the URDF file"):
        load_model(tmp_path / "missing.urdf")
    with pytest.raises(ValueError, match="no link named 'tool'"):
        load_model(tip="tool")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot><link></robot>")
    with pytest.raises(ValueError, match="not a valid URDF"):
        load_model(bad)
    with pytest.raises(ValueError, match=r"fk: q: expected shape \(6,\)"):
        load_model().fk(np.zeros(5))


def test_an_encoder_jump_is_rejected_and_a_real_re_zero_is_taken(model):
    est = core.WrenchEstimator(model)
    for k in range(300):
        est.push(k * 1e-3, Q_MID)
    jumped = Q_MID.copy()
    jumped[1] += 0.5  # 0.5 rad in 1 ms: 50x the URDF's 10 rad/s
    assert est.push(0.300, jumped) & core.Status.REJECTED_SAMPLE
    assert est.counters["jumps"] == 1
    assert np.linalg.norm(est.estimate(0.300).F_S) < 1e-3  # no spike
    # the encoders really read the new angle: after max_gap without an accepted sample the
    # filter restarts from it
    for k in range(1, 40):
        flags = est.push(0.300 + k * 1e-3, jumped)
    within_gap = sum(1 for k in range(40) if (0.300 + k * 1e-3) - 0.299 <= 0.02)
    assert est.counters["gaps"] == 1 and est.counters["jumps"] == within_gap
    assert flags & core.Status.STALE  # refilling its window
    # a lone glitch costs one sample, nothing more
    est = core.WrenchEstimator(model)
    for k in range(300):
        est.push(k * 1e-3, Q_MID)
    assert est.push(0.300, jumped) & core.Status.REJECTED_SAMPLE
    assert not est.push(0.301, Q_MID) & core.Status.REJECTED_SAMPLE
    assert est.counters["gaps"] == 0


@pytest.mark.parametrize("t", [np.nan, np.inf, -np.inf])
def test_estimate_at_a_non_finite_time_is_zero_and_flagged(model, t):
    est = core.WrenchEstimator(model)
    device = core.VirtualDevice(model, Q_MID, seed=1)
    run = device.run(core.WrenchProfile("constant", axis=[0, 0, 1.0], force=0.05), 0.5)
    for tk, q in zip(run["t"], run["q_meas"]):
        est.push(tk, q)
    e = est.estimate(t)
    assert e.status & core.Status.STALE and e.status & core.Status.BAD_INPUT
    assert not e.F_S.any() and not e.F_B.any()


@pytest.mark.parametrize(
    "edit, message",
    [
        (('<axis xyz="0 1 0"/>', '<axis xyz="0 0 0"/>', 1), "joint 'shoulder' has a zero axis"),
        ((r"<inertial>.*?</inertial>", "", 0), "the mass matrix is not positive definite"),
    ],
)
def test_device_files_without_usable_axes_or_inertia_raise(tmp_path, edit, message):
    import re

    pattern, replacement, count = edit
    text = re.sub(pattern, replacement, DEFAULT_URDF.read_text(), count=count, flags=re.S)
    bad = tmp_path / "bad.urdf"
    bad.write_text(text)
    with pytest.raises(ValueError, match=message):
        load_model(bad)


def perturbed_unit(tmp_path, mass=1.0, friction=1.0):
    from dvf_rt.device import perturbed_urdf

    return perturbed_urdf(tmp_path / f"omni_m{mass}_f{friction}.urdf", mass, friction)


def test_perturbed_urdf_moves_each_link_on_its_own_and_zero_spread_is_the_old_scaling(tmp_path):
    from dvf_rt.device import perturbed_urdf

    nominal = chain(DEFAULT_URDF)
    scaled = chain(perturbed_urdf(tmp_path / "a.urdf", mass=1.15, friction=1.2))
    for a, b in zip(nominal, scaled):
        assert b.mass == pytest.approx(1.15 * a.mass, rel=1e-15)
        np.testing.assert_allclose(b.com, a.com, rtol=0, atol=0)
        assert b.friction == pytest.approx(1.2 * a.friction, rel=1e-15)
    spread = chain(perturbed_urdf(tmp_path / "b.urdf", spread=0.15, seed=4))
    ratios = np.array([b.mass / a.mass for a, b in zip(nominal, spread)])
    assert np.all(np.abs(ratios - 1.0) <= 0.15) and np.ptp(ratios) > 0.05, ratios
    for a, b in zip(nominal, spread):  # every link's centre moved, within the spread
        assert np.abs(b.com - a.com).max() > 0.0
        assert np.all(np.abs(b.com - a.com) <= 0.15 * np.abs(a.com) + 0.0015 + 1e-15)


def released_acceleration(model, q0, **device_kw):
    """The unit's joint acceleration just after release (no hand, at rest): from 2 ms of its
    motion, q - q0 = qdd t^2 / 2."""
    device = core.VirtualDevice(model, q0, quantization=0.0, **device_kw)
    for _ in range(2):
        device.step(np.zeros(6))
    return 2.0 * (device.q - q0) / device.time**2


@pytest.mark.parametrize("case", ["own", "nominal", "scaled", "none"])
def test_the_virtual_units_gravity_compensation(tmp_path, model, links, case):
    """M qdd = G_m - G at rest (on a unit without friction), with the numpy oracle's M and G of
    the unit: compensated by its own model it stays; by a nominal model that differs, or 10 %
    too much, or not at all, it moves off as the torque left over says."""
    unit_urdf = perturbed_unit(tmp_path, mass=1.15, friction=0.0)  # friction would hold it
    unit = chain(unit_urdf)
    q0 = Q_MID
    M = np.column_stack([rne(unit, q0, np.zeros(6), e, np.zeros(3)) for e in np.eye(6)])
    G = rne(unit, q0, np.zeros(6), np.zeros(6), GRAVITY)
    G_model = rne(links, q0, np.zeros(6), np.zeros(6), GRAVITY)
    kw, G_m = {
        "own": ({}, G),
        "nominal": ({"compensation": "nominal", "nominal": model}, G_model),
        "scaled": (
            {"compensation": "nominal", "nominal": model, "compensation_scale": 1.1},
            1.1 * G_model,
        ),
        "none": ({"compensation": "none"}, np.zeros(6)),
    }[case]
    qdd = released_acceleration(load_model(unit_urdf), q0, **kw)
    expected = np.linalg.solve(M, G_m - G)
    if case == "own":
        np.testing.assert_allclose(qdd, 0.0, atol=1e-9)
    else:
        assert np.abs(expected).max() > 0.1  # the torque left over moves it measurably
        np.testing.assert_allclose(qdd, expected, rtol=0.02, atol=0.02 * np.abs(expected).max())


def test_the_virtual_units_compensation_and_friction_options_are_checked(model):
    with pytest.raises(ValueError, match="nominal model is needed"):
        core.VirtualDevice(model, Q_MID, compensation="nominal")
    with pytest.raises(ValueError, match="and only then"):
        core.VirtualDevice(model, Q_MID, nominal=model)
    with pytest.raises(ValueError, match="not one of own, nominal, none"):
        core.VirtualDevice(model, Q_MID, compensation="driver")
    with pytest.raises(ValueError, match="stribeck >= 0"):
        core.VirtualDevice(model, Q_MID, stribeck=-0.1)


def test_stribeck_friction_holds_back_a_slow_hand_the_model_does_not_know_of(model):
    """Static friction above the Coulomb level resists a slow push: the elbow, which the
    0.5 Hz hand along y turns slowly, travels less than half as far with static friction four
    times the Coulomb level; a ripple changes its path too."""
    travel = []
    for kw in ({}, {"stribeck": 3.0}, {"ripple": 0.5, "ripple_period": 0.02}):
        device = core.VirtualDevice(model, Q_MID, quantization=0.0, **kw)
        run = device.run(core.WrenchProfile("sinusoid", axis=[0, 1.0, 0], frequency=0.5), 2.0)
        travel.append(np.abs(np.diff(run["q"][:, 2])).sum())  # [rad] the elbow's
    assert travel[1] < 0.5 * travel[0], travel
    assert abs(travel[2] - travel[0]) > 0.01 * travel[0], travel


@pytest.mark.parametrize(
    "mass, friction, bound",
    # Measured (force along x, y, z, 0.5 Hz, aligned by the filter's delay): nominal 6.7, 3.6,
    # 1.9 %; masses +-15 %: up to 8.4 %; friction +20 %: 16-17 % on every axis.
    [(1.0, 1.0, 0.08), (1.15, 1.0, 0.10), (0.85, 1.0, 0.10), (1.0, 1.2, 0.20)],
)
def test_sg_estimate_against_a_device_that_differs_from_the_model(
    tmp_path, model, mass, friction, bound
):
    true_device = load_model(perturbed_unit(tmp_path, mass, friction))
    errors = []
    for axis in ([1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]):
        device = core.VirtualDevice(true_device, Q_MID, seed=0)
        run = device.run(core.WrenchProfile("sinusoid", axis=axis, frequency=0.5), 6.0)
        est, F, _ = estimate_run(model, run)
        errors.append(aligned_error(est, F, run, "force"))
    assert max(errors) < bound, errors
    if friction != 1.0:  # the model error shows: a friction mismatch is not hidden by noise
        assert min(errors) > 0.10, errors


# ---- The momentum observer (estimator mode "observer") -------------------------------------


def test_momentum_is_the_gradient_of_the_oracles_kinetic_energy(model, links, rng):
    """M qd = dT/dqd and C(q, qd)^T qd = dT/dq (Lagrange's equations with Mdot = C + C^T), with
    T from the numpy oracle's frames and joint axes (no mass matrix), differentiated by complex
    steps: exact to rounding, so the one recursive pass is held to 1e-12."""
    h = 1e-30
    for _ in range(20):
        q, qd = random_q(model, rng), rng.uniform(-3.0, 3.0, 6)
        dT_dq = np.array([kinetic_energy(links, q + 1j * h * e, qd).imag / h for e in np.eye(6)])
        dT_dqd = np.array([kinetic_energy(links, q, qd + 1j * h * e).imag / h for e in np.eye(6)])
        p, ct_qd = model.momentum(q, qd)
        np.testing.assert_allclose(p, dT_dqd, rtol=1e-12, atol=1e-12 * np.abs(dT_dqd).max())
        np.testing.assert_allclose(ct_qd, dT_dq, rtol=1e-12, atol=1e-12 * np.abs(dT_dq).max())
        np.testing.assert_allclose(p, model.mass_matrix(q) @ qd, rtol=1e-12, atol=1e-15)
        assert np.abs(dT_dq).max() > 1e-4  # the Coriolis term is not vacuously zero here


def test_coriolis_transpose_matches_christoffel_symbols_by_finite_differences(model, rng):
    """C(q, qd)^T qd against C built from the Christoffel symbols of M (numpy central
    differences of the mass matrix): C_ij = sum_k G_ijk qd_k with
    G_ijk = (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) / 2."""
    h = 1e-6
    for _ in range(5):
        q = Q_MID + rng.uniform(-0.2, 0.2, 6)
        qd = rng.uniform(-1.0, 1.0, 6)
        dM = np.empty((6, 6, 6))  # dM[:, :, k] = dM/dq_k
        for k in range(6):
            e = np.zeros(6)
            e[k] = h
            dM[:, :, k] = (model.mass_matrix(q + e) - model.mass_matrix(q - e)) / (2 * h)
        G = 0.5 * (dM + dM.transpose(0, 2, 1) - dM.transpose(2, 0, 1))
        C = np.einsum("ijk,k->ij", G, qd)
        np.testing.assert_allclose(C @ qd, model.coriolis(q, qd), atol=1e-9)
        np.testing.assert_allclose(model.momentum(q, qd)[1], C.T @ qd, atol=1e-8)


def phase_delay(F, ref, t, f):
    """Delay [s] of the f-Hz component of F behind ref, weighted over the axes by power."""
    E = np.exp(-2j * np.pi * f * t)[:, None]
    a, b = (F * E).sum(0), (ref * E).sum(0)
    return float(np.sum(np.angle(b * np.conj(a)) * np.abs(b) ** 2) / np.sum(np.abs(b) ** 2)) / (
        2 * np.pi * f
    )


def observer_errors(model, quantization, **kw):
    """Unaligned relative RMS force error per axis and the group delay at 0.5 Hz."""
    out = []
    for axis in ([1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]):
        device = core.VirtualDevice(model, Q_MID, seed=0, quantization=quantization)
        run = device.run(core.WrenchProfile("sinusoid", axis=axis, frequency=0.5), 8.0)
        est, F, _ = estimate_run(model, run, mode="observer", **kw)
        keep = slice(2000, None)
        ref, Fk = run["F_S"][keep, 3:], F[keep, 3:]
        err = np.sqrt(np.mean(np.sum((Fk - ref) ** 2, 1)) / np.mean(np.sum(ref**2, 1)))
        out.append((err, phase_delay(Fk, ref, run["t"][keep], 0.5)))
    return est, out


def test_observer_is_exact_without_encoder_steps_and_its_delay_is_2_over_K(model):
    # the friction's velocity from the same filter (the adaptive window's delay varies with
    # the speed, which is its point)
    est, rows = observer_errors(model, 0.0, friction_window=0)
    for _, delay in rows:
        assert delay == pytest.approx(est.delay, abs=1.5e-3)
    # aligned by its delay the estimate is the hand's wrench (the model is the device's)
    device = core.VirtualDevice(model, Q_MID, seed=0, quantization=0.0)
    run = device.run(core.WrenchProfile("sinusoid", axis=[0, 1.0, 0], frequency=0.5), 6.0)
    est, F, _ = estimate_run(model, run, mode="observer", friction_window=0)
    d = int(round(est.delay * 1000))
    ref = run["F_S"][1500 : len(F) - d, 3:]
    err = F[1500 + d :, 3:] - ref
    assert np.sqrt(np.mean(np.sum(err**2, 1)) / np.mean(np.sum(ref**2, 1))) < 0.01


def test_observer_meets_the_lag_and_error_goals_with_fine_encoders(model):
    """Encoder steps of 1e-5 rad (the adaptive window's band set to them, its longest window
    30 samples), window 11, K 300: group delay 14, 9, 10 ms; unaligned error 5.4, 3.4, 3.4 %
    on x, y, z (goals: 15 ms; 15, 8, 8 %)."""
    kw = dict(velocity_window=11, encoder_step=1e-5, friction_window=30)
    est, rows = observer_errors(model, 1e-5, **kw)
    (ex, dx), (ey, dy), (ez, dz) = rows
    assert max(dx, dy, dz) <= 0.015
    assert ex <= 0.15 and ey <= 0.08 and ez <= 0.08, rows


def test_the_adaptive_friction_window_halves_the_x_error_at_coarse_encoders(model):
    """1e-4 rad encoders: pushed along x the elbow crawls inside the Coulomb band, one
    encoder step every 33 ms or more, and its friction torque is most of its torque. The
    short filter's velocity gives x 32 % (docs/estimator.md); the adaptive window on the raw
    encoders 17 %; y and z stay within 8 % either way."""
    _, with_window = observer_errors(model, 1e-4)
    _, without = observer_errors(model, 1e-4, friction_window=0)
    print(f"x error with the window {with_window[0][0]:.3f}, without {without[0][0]:.3f}")
    assert with_window[0][0] < 0.2 < 0.3 < without[0][0]
    assert all(e <= 0.08 for e, _ in with_window[1:] + without[1:])


def test_observer_held_still_is_quiet(model):
    """Encoder noise of 1e-5 rad (the default virtual device has none: held still, its
    quantised joints are constant and both modes give exactly zero): 2.3 mN at most (sg:
    0.5 mN)."""
    device = core.VirtualDevice(model, Q_MID, seed=3, noise=1e-5)
    run = device.run(core.WrenchProfile("none"), 3.0)
    _, F, _ = estimate_run(model, run, mode="observer")
    assert np.abs(F[1000:, 3:]).max() < 5e-3


def test_both_modes_drive_the_simulator(model):
    from dvf_rt.config import DEVICE_START, Scenario
    from dvf_rt.metrics import summary

    sc = Scenario(duration=3.0)
    kw = dict(
        duration=3.0,
        g0=sc.initial_pose(),
        controller=sc.controller(),
        wrench=sc.profile(),
        device=model,
        device_q0=DEVICE_START,
    )
    sg = summary(core.simulate(sc.sphere(), estimator="sg", **kw), settle=1.0)
    obs = summary(core.simulate(sc.sphere(), estimator="observer", **kw), settle=1.0)
    assert obs["TTE"] < 2 * sg["TTE"] and np.isfinite(obs["TFI"])
    with pytest.raises(ValueError, match="estimator: 'kalman' is not one of sg, observer"):
        core.simulate(sc.sphere(), estimator="kalman", **kw)
