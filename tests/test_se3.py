"""SE(3) core (paper eqs. 1-11, 25) against independent oracles.

Oracles: scipy's Rotation for SO(3), scipy.linalg expm/logm for the matrix exponential and
logarithm, quadrature for A(psi), the Bernoulli series of eq. 25 and finite differences.
"""

import numpy as np
import pytest
from conftest import rotation_vectors, twists, unit_vectors, vee4
from hypothesis import given
from hypothesis import strategies as st
from scipy.linalg import expm, logm
from scipy.spatial.transform import Rotation
from scipy.special import bernoulli, factorial

from dvf_rt import core


def hat4(X):
    """Independent 4x4 hat of (psi, q)."""
    w, v = X[:3], X[3:]
    M = np.zeros((4, 4))
    M[:3, :3] = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
    M[:3, 3] = v
    return M


def skew(w):
    return hat4(np.r_[w, 0, 0, 0])[:3, :3]


def pose(X):
    return expm(hat4(X))


# ---- hat / vee ---------------------------------------------------------------


@given(rotation_vectors(), rotation_vectors())
def test_hat_is_cross_product(x, y):
    np.testing.assert_allclose(core.hat(x) @ y, np.cross(x, y), atol=1e-15)
    np.testing.assert_array_equal(core.vee(core.hat(x)), x)


@given(twists())
def test_hat_vee_round_trip_se3(X):
    np.testing.assert_array_equal(core.hat(X), hat4(X))
    np.testing.assert_array_equal(core.vee(core.hat(X)), X)


# ---- SO(3) ---------------------------------------------------------------------


@given(rotation_vectors(max_angle=np.pi))
def test_so3_exp_matches_scipy(psi):
    np.testing.assert_allclose(core.so3_exp(psi), Rotation.from_rotvec(psi).as_matrix(), atol=1e-14)


@given(rotation_vectors(max_angle=np.pi - 1e-6))
def test_so3_log_matches_scipy(psi):
    R = Rotation.from_rotvec(psi).as_matrix()
    np.testing.assert_allclose(core.so3_log(R), Rotation.from_matrix(R).as_rotvec(), atol=1e-9)


@given(rotation_vectors(max_angle=np.pi - 1e-3))
def test_so3_round_trip_away_from_pi(psi):
    np.testing.assert_allclose(core.so3_log(core.so3_exp(psi)), psi, rtol=0, atol=1e-12)
    R = Rotation.from_rotvec(psi).as_matrix()
    np.testing.assert_allclose(core.so3_exp(core.so3_log(R)), R, rtol=0, atol=1e-12)


@given(unit_vectors(), st.floats(0.0, 1e-6))
def test_so3_round_trip_near_zero(axis, angle):
    psi = angle * axis
    np.testing.assert_allclose(core.so3_log(core.so3_exp(psi)), psi, rtol=0, atol=1e-18)
    np.testing.assert_allclose(
        core.so3_exp(psi), Rotation.from_rotvec(psi).as_matrix(), rtol=0, atol=4e-16
    )


@given(unit_vectors(), st.floats(0.0, 1e-6))
def test_so3_round_trip_near_pi(axis, gap):
    psi = (np.pi - gap) * axis
    out = core.so3_log(core.so3_exp(psi))
    if gap < 1e-12:  # at pi, psi and -psi are the same rotation; round-off picks one
        out = np.copysign(1.0, out @ psi) * out
    np.testing.assert_allclose(out, psi, rtol=0, atol=1e-9)
    R = Rotation.from_rotvec(psi).as_matrix()
    np.testing.assert_allclose(core.so3_exp(core.so3_log(R)), R, rtol=0, atol=1e-9)


@pytest.mark.parametrize("axis", [np.eye(3)[0], np.eye(3)[1], np.eye(3)[2], np.ones(3) / 3**0.5])
def test_so3_log_exactly_pi(axis):
    R = 2 * np.outer(axis, axis) - np.eye(3)  # rotation by pi about axis
    psi = core.so3_log(R)
    assert np.linalg.norm(psi) == pytest.approx(np.pi, abs=1e-15)
    np.testing.assert_allclose(np.abs(psi), np.pi * np.abs(axis), atol=1e-15)
    np.testing.assert_allclose(core.so3_exp(psi), R, atol=1e-15)


def test_so3_log_identity_is_zero():
    np.testing.assert_array_equal(core.so3_log(np.eye(3)), np.zeros(3))


@given(rotation_vectors(max_angle=np.pi))
def test_left_jacobian_is_the_integral_of_exp(psi):
    # A(psi) = int_0^1 exp(s psi^) ds, by 20-point Gauss-Legendre quadrature.
    s, w = np.polynomial.legendre.leggauss(20)
    A = sum(wi * expm(0.5 * (si + 1) * skew(psi)) for si, wi in zip(s, w)) / 2
    np.testing.assert_allclose(core.so3_left_jacobian(psi), A, atol=1e-13)
    np.testing.assert_allclose(
        core.so3_left_jacobian_inv(psi) @ core.so3_left_jacobian(psi), np.eye(3), atol=1e-12
    )


def test_so3_project_repairs_drift(rng):
    R = Rotation.from_rotvec([0.3, -0.2, 0.9]).as_matrix()
    noisy = R + 1e-4 * rng.standard_normal((3, 3))
    P = core.so3_project(noisy)
    np.testing.assert_allclose(P.T @ P, np.eye(3), atol=1e-14)
    assert np.linalg.det(P) == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_allclose(P, R, atol=1e-3)


# ---- SE(3) ---------------------------------------------------------------------


@given(twists(scale=2.0))
def test_se3_exp_matches_expm(X):
    np.testing.assert_allclose(core.se3_exp(X), expm(hat4(X)), atol=1e-13)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # scipy's logm norm estimate near I
@given(twists(max_angle=np.pi - 1e-2, scale=2.0))
def test_se3_log_matches_logm(X):
    g = expm(hat4(X))
    np.testing.assert_allclose(core.se3_log(g), vee4(np.real(logm(g))), atol=1e-9)


@given(twists(max_angle=np.pi - 1e-3, scale=2.0))
def test_se3_round_trip_away_from_pi(X):
    np.testing.assert_allclose(core.se3_log(core.se3_exp(X)), X, rtol=0, atol=1e-12)
    g = core.se3_exp(X)
    np.testing.assert_allclose(core.se3_exp(core.se3_log(g)), g, rtol=0, atol=1e-12)


@given(unit_vectors(), st.floats(0.0, 1e-6), st.sampled_from([0.0, 1.0]), twists())
def test_se3_round_trip_near_zero_and_pi(axis, gap, at_pi, other):
    psi = (np.pi - gap) * axis if at_pi else gap * axis
    X = np.r_[psi, other[3:]]
    g = core.se3_exp(X)
    np.testing.assert_allclose(core.se3_exp(core.se3_log(g)), g, rtol=0, atol=1e-9)
    if not (at_pi and gap < 1e-12):  # at pi the sign of psi is not unique
        np.testing.assert_allclose(core.se3_log(g), X, rtol=0, atol=1e-9)


@given(twists(scale=2.0))
def test_se3_inv(X):
    g = core.se3_exp(X)
    np.testing.assert_allclose(core.se3_inv(g) @ g, np.eye(4), atol=1e-14)


@given(twists(scale=2.0), twists(scale=2.0))
def test_adjoint_of_product(X, Y):
    g, h = core.se3_exp(X), core.se3_exp(Y)
    np.testing.assert_allclose(core.adjoint(g @ h), core.adjoint(g) @ core.adjoint(h), atol=1e-12)


@given(twists(scale=2.0), twists(scale=2.0))
def test_adjoint_is_conjugation(X, Y):
    # eq. 2: Ad_g Y = g Y g^-1, and exp(Ad_g Y) = g exp(Y) g^-1
    g = core.se3_exp(X)
    gi = np.linalg.inv(g)
    np.testing.assert_allclose(hat4(core.adjoint(g) @ Y), g @ hat4(Y) @ gi, atol=1e-12)
    np.testing.assert_allclose(
        core.se3_exp(core.adjoint(g) @ Y), g @ core.se3_exp(Y) @ gi, atol=1e-11
    )


@given(twists(scale=2.0), twists(scale=2.0))
def test_ad_is_the_bracket(X, Y):
    # eq. 3: ad_X Y = XY - YX
    A, B = hat4(X), hat4(Y)
    np.testing.assert_allclose(core.ad(X) @ Y, vee4(A @ B - B @ A), atol=1e-14)


@given(twists(scale=2.0), twists(), twists())
def test_dual_adjoint_preserves_the_pairing(X, V2, F1):
    # V_1 = Ad_g V_2 and F_2 = Ad*_g F_1 give F_1 . V_1 == F_2 . V_2 (MATH.md)
    g = core.se3_exp(X)
    V1 = core.adjoint(g) @ V2
    F2 = core.dual_adjoint(g) @ F1
    assert F1 @ V1 == pytest.approx(F2 @ V2, abs=1e-12)
    R, p = g[:3, :3], g[:3, 3]
    expected = np.block([[R.T, -R.T @ skew(p)], [np.zeros((3, 3)), R.T]])
    np.testing.assert_allclose(core.dual_adjoint(g), expected, atol=1e-15)


@given(twists(scale=2.0))
def test_norm_is_eq_11(X):
    g = core.se3_exp(X)
    L = hat4(core.se3_log(g))
    assert core.se3_norm(g) == pytest.approx(0.5 * np.sqrt(np.trace(L.T @ L)), rel=1e-12)
    assert core.se3_norm(X) == pytest.approx(0.5 * np.sqrt(2 * X[:3] @ X[:3] + X[3:] @ X[3:]))


# ---- B_X (eq. 25) ------------------------------------------------------------------


def bernoulli_series(X, terms=60):
    """sum_n (-1)^n B_n / n! ad_X^n with B_1 = -1/2 (eq. 25); converges for |psi| < 2 pi."""
    B = bernoulli(terms)
    ad = core.ad(X)
    out, power = np.zeros((6, 6)), np.eye(6)
    for n in range(terms):
        out += (-1) ** n * B[n] / factorial(n) * power
        power = power @ ad
    return out


@given(twists(max_angle=2.0, scale=2.0))
def test_dexp_inv_is_the_bernoulli_series(X):
    np.testing.assert_allclose(core.dexp_inv(X), bernoulli_series(X), atol=1e-11)


@given(twists(max_angle=np.pi, scale=2.0))
def test_dexp_inv_fixes_X(X):
    np.testing.assert_allclose(core.dexp_inv(X) @ X, X, atol=1e-12)


@given(twists(max_angle=np.pi - 1e-3, scale=2.0))
def test_dexp_inv_on_translations_is_A_inverse_transpose(X):
    q = X[3:]
    out = core.dexp_inv(X) @ np.r_[0, 0, 0, q]
    np.testing.assert_allclose(out[:3], 0, atol=1e-15)
    np.testing.assert_allclose(
        out[3:], np.linalg.inv(core.so3_left_jacobian(X[:3])).T @ q, atol=1e-11
    )


@given(twists(max_angle=np.pi - 0.05, scale=2.0), twists(scale=1.0))
def test_dexp_inv_is_the_derivative_of_log(X, V):
    # e(t) = e0 exp(t V_e): d/dt log(e) at t = 0 equals B_X V_e, by central differences.
    e0 = core.se3_exp(X)
    h = 1e-6
    plus = core.se3_log(e0 @ core.se3_exp(h * V))
    minus = core.se3_log(e0 @ core.se3_exp(-h * V))
    np.testing.assert_allclose(core.dexp_inv(X) @ V, (plus - minus) / (2 * h), atol=1e-7)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-4, 0.0999, 0.1, 0.1001, 1.0, 3.0])
def test_dexp_inv_is_smooth_across_the_series_switch(angle):
    X = np.r_[angle * np.array([0.6, 0.0, 0.8]), 0.3, -0.2, 0.5]
    np.testing.assert_allclose(core.dexp_inv(X), bernoulli_series(X), atol=1e-13)


# ---- bad input --------------------------------------------------------------------


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: core.so3_exp([1.0, 2.0]), r"so3_exp: psi: expected shape \(3,\), got \(2,\)"),
        (lambda: core.so3_exp([1.0, np.nan, 0.0]), r"so3_exp: psi: entry 1 is nan"),
        (lambda: core.se3_exp(np.ones((2, 3))), r"se3_exp: X: expected shape \(6,\)"),
        (lambda: core.se3_exp("abcdef"), r"se3_exp: X: expected a numeric array, got str"),
        (lambda: core.so3_log(2 * np.eye(3)), r"so3_log: R: not a rotation matrix"),
        (lambda: core.so3_log(np.diag([1.0, 1.0, -1.0])), r"so3_log: R: not a rotation"),
        (lambda: core.se3_log(np.eye(3)), r"se3_log: g: expected shape \(4, 4\), got \(3, 3\)"),
        (
            lambda: core.se3_log(np.r_[np.eye(4)[:3], [[0, 0, 1, 1]]]),
            r"se3_log: g: last row is",
        ),
        (
            lambda: core.adjoint(np.diag([1.0, 1.0, 1.0, np.inf])),
            r"adjoint: g: entry \(3, 3\) is inf",
        ),
        (lambda: core.vee(np.eye(3)), r"vee: M: not skew-symmetric"),
        (lambda: core.dexp_inv([7.0, 0, 0, 0, 0, 0]), r"dexp_inv: X: \|psi\| = 7.0+ >= 2 pi"),
    ],
)
def test_bad_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_slight_drift_is_accepted_and_large_drift_rejected():
    R = Rotation.from_rotvec([0.1, 0.2, 0.3]).as_matrix()
    core.so3_log(R * (1 + 1e-9))  # round-off drift: used as given
    with pytest.raises(ValueError, match="within 1e-06"):
        core.so3_log(R * (1 + 1e-4))


@given(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_rpy_of_inverts_the_daemons_rotation_from_rpy(roll, pitch, yaw):
    """config.rpy_of (the proxy.rpy `dvf-rt up` gives the daemon) recovers the angles that
    scipy's extrinsic xyz Euler rotation Rz(yaw) Ry(pitch) Rx(roll) was built from, and the
    core's rotation_from_rpy of them is that rotation."""
    from dvf_rt.config import rpy_of

    R = Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix()
    np.testing.assert_allclose(rpy_of(R), [roll, pitch, yaw], atol=1e-9)
    np.testing.assert_allclose(core.rotation_from_rpy([roll, pitch, yaw]), R, atol=1e-12)
