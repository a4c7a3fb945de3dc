"""Compliance from motion screws (eqs. 16-18) and the primitives of Table 1."""

import numpy as np
import pytest
from conftest import twists
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.linalg import null_space, orth

from dvf_rt import core

screw_sets = st.integers(1, 6).flatmap(
    lambda m: st.tuples(
        arrays(np.float64, (m, 6), elements=st.floats(-1, 1)).filter(
            lambda S: np.linalg.matrix_rank(S, tol=1e-3) == S.shape[0]
        ),
        arrays(np.float64, m, elements=st.floats(0.01, 10.0)),
    )
)


def point_velocity(S, x):
    """Velocity of the point x under the spatial twist S = (w, v): v + w x x."""
    return S[3:] + np.cross(S[:3], x)


@given(screw_sets)
def test_compliance_is_symmetric_psd_with_rank_of_the_screws(Sc):
    S, c = Sc
    C = core.compliance_from_screws(S, c)
    np.testing.assert_allclose(C, sum(ci * np.outer(s, s) for s, ci in zip(S, c)), atol=1e-14)
    np.testing.assert_array_equal(C, C.T)
    assert np.linalg.eigvalsh(C).min() > -1e-12
    assert core.numerical_rank(C) == S.shape[0] == np.linalg.matrix_rank(C, tol=1e-9 * c.max())


def test_dependent_screws_allowed_on_request_give_lower_rank():
    S = np.array([[0, 0, 1, 0, 0, 0], [0, 0, 2, 0, 0, 0], [0, 0, 0, 1, 0, 0]], float)
    C = core.compliance_from_screws(S, require_independent=False)
    assert core.numerical_rank(C) == 2


@given(screw_sets, twists(scale=0.1), arrays(np.float64, 6, elements=st.floats(-5, 5)))
def test_power_is_the_same_in_every_frame(Sc, X, F_a):
    # eq. 18 corrected: C^a = Ad_g C^b Ad_g^T with F^b = Ad_g^T F^a.
    S, c = Sc
    C_b = core.compliance_from_screws(S, c)
    g = core.se3_exp(X)
    C_a = core.compliance_change_frame(C_b, g)
    F_b = core.adjoint(g).T @ F_a
    assert F_a @ C_a @ F_a == pytest.approx(F_b @ C_b @ F_b, rel=1e-10, abs=1e-12)
    # and the twist it produces is the same twist seen in the other frame
    np.testing.assert_allclose(C_a @ F_a, core.adjoint(g) @ (C_b @ F_b), atol=1e-10)


@given(screw_sets)
def test_constrained_wrenches_give_no_twist(Sc):
    S, c = Sc
    C = core.compliance_from_screws(S, c)
    A = core.allowable_subspace(C)
    N = core.constrained_subspace(C)
    assert A.shape == (S.shape[0], 6) and N.shape == (6 - S.shape[0], 6)
    np.testing.assert_allclose(np.vstack([A, N]) @ np.vstack([A, N]).T, np.eye(6), atol=1e-12)
    for F in N:
        np.testing.assert_allclose(C @ F, 0, atol=1e-12)
        np.testing.assert_allclose(S @ F, 0, atol=1e-10)  # reciprocal to every allowable screw
    # the allowable subspace is the span of the screws
    np.testing.assert_allclose(orth(S.T) @ orth(S.T).T, A.T @ A, atol=1e-10)


def test_sphere_set_is_the_papers():
    g_d = core.se3_exp(np.array([0.3, -0.2, 0.5, 0.01, 0.02, 0.015]))
    R, p = g_d[:3, :3], g_d[:3, 3]
    S = core.screws_surface(g_d)
    np.testing.assert_allclose(S[0], np.r_[0, 0, 0, R[:, 0]], atol=1e-15)
    np.testing.assert_allclose(S[1], np.r_[0, 0, 0, R[:, 1]], atol=1e-15)
    np.testing.assert_allclose(S[2], np.r_[R[:, 2], np.cross(p, R[:, 2])], atol=1e-15)
    # S3 is the roll about the normal line through p_d: p_d does not move
    np.testing.assert_allclose(point_velocity(S[2], p), 0, atol=1e-16)
    C = core.compliance_from_screws(S)
    assert core.numerical_rank(C) == 3
    # Wrenches (m, f) about the origin: a push along the normal through p_d, and a moment
    # tilting the shaft, are constrained; a tangent force slides the tool.
    push = np.r_[np.cross(p, R[:, 2]), R[:, 2]]
    tilt = np.r_[R[:, 0], 0, 0, 0]
    np.testing.assert_allclose(C @ push, 0, atol=1e-15)
    np.testing.assert_allclose(C @ tilt, 0, atol=1e-15)
    slide = np.r_[np.cross(p, R[:, 0]), R[:, 0]]
    V = C @ slide
    np.testing.assert_allclose(point_velocity(V, p), R[:, 0], atol=1e-15)


def test_primitive_geometry_by_point_velocities():
    s, r = np.array([0.0, 0.6, 0.8]), np.array([0.1, -0.2, 0.3])
    S = core.screw_rotation_about_line(s, r)
    for k in (-1.0, 0.0, 2.5):  # points of the line stay fixed
        np.testing.assert_allclose(point_velocity(S, r + k * s), 0, atol=1e-15)
    center, shaft = np.array([0.05, 0.0, 0.1]), np.array([0.0, 0.0, 1.0])
    rcm = core.screws_remote_center(center, shaft)
    assert rcm.shape == (4, 6)
    for S in rcm[:3]:
        np.testing.assert_allclose(point_velocity(S, center), 0, atol=1e-16)
    np.testing.assert_allclose(rcm[3], np.r_[0, 0, 0, shaft])
    line = core.screws_line([2.0, 0, 0], r, allow_roll=True)
    assert line.shape == (2, 6)
    for S in line:  # every point of the line moves along it
        v = point_velocity(S, r + 0.3 * np.array([1.0, 0, 0]))
        np.testing.assert_allclose(np.cross(v, [1.0, 0, 0]), 0, atol=1e-15)
    assert core.screws_line([0, 0, 1.0], r, allow_roll=False).shape == (1, 6)
    plane = core.screws_plane([1.0, 0, 0], [0, 1.0, 0], r)
    np.testing.assert_allclose(plane[2], np.r_[0, 0, 1, np.cross(r, [0, 0, 1])])


def test_unit_screw_at_a_point():
    g = np.eye(4)
    g[:3, 3] = [0.02, 0.0, 0.0]
    S = core.screw_rotation_about_line([0, 0, 3.0], [0, 0, 0.0])  # about z through the origin
    U = core.unit_screw_at(S, g)
    assert np.linalg.norm(point_velocity(U, g[:3, 3])) == pytest.approx(1.0)
    roll = core.screw_rotation_about_line([0, 0, 2.0], g[:3, 3])  # through the point itself
    np.testing.assert_allclose(core.unit_screw_at(roll, g)[:3], [0, 0, 1.0])


def test_fixed_configuration_and_trajectory_tracking():
    g_d = core.se3_exp(np.array([0.1, 0.2, 0.0, 0.01, 0.0, 0.02]))
    g = core.se3_exp(np.array([0.2, 0.1, 0.1, 0.02, 0.01, 0.0]))
    S = core.screws_fixed_configuration(g_d, g)
    log_e = core.se3_log(core.se3_inv(g_d) @ g)
    np.testing.assert_allclose(S[0], log_e / np.linalg.norm(log_e[:3]), atol=1e-14)
    assert core.screws_fixed_configuration(g, g).shape == (0, 6)
    V_d = np.array([0.0, 0, 0, 0.01, 0, 0])
    assert core.screws_trajectory_tracking(V_d, g_d, g).shape == (2, 6)
    parallel = core.screws_trajectory_tracking(log_e * 3, g_d, g)
    assert parallel.shape == (1, 6)
    assert core.screws_trajectory_tracking(np.zeros(6), g_d, g_d).shape == (0, 6)


def test_intersection_and_sum_against_null_space_oracle(rng):
    r = np.zeros(3)
    xy = core.screws_plane([1.0, 0, 0], [0, 1.0, 0], r)
    xz = core.screws_plane([1.0, 0, 0], [0, 0, 1.0], r)
    both = core.screw_intersection(xy, xz)
    np.testing.assert_allclose(np.abs(both), [[0, 0, 0, 1, 0, 0]], atol=1e-12)
    for _ in range(20):
        A = rng.standard_normal((rng.integers(1, 6), 6))
        B = rng.standard_normal((rng.integers(1, 6), 6))
        inter = core.screw_intersection(A, B)
        # oracle: x = A^T a = B^T b, i.e. the null space of [A^T, -B^T]
        ns = null_space(np.hstack([A.T, -B.T]))
        expected = 0 if ns.size == 0 else np.linalg.matrix_rank(A.T @ ns[: A.shape[0]])
        assert inter.shape[0] == expected
        total = core.screw_sum(A, B)
        assert total.shape[0] == np.linalg.matrix_rank(np.vstack([A, B]))
        for basis in (inter, total):
            np.testing.assert_allclose(basis @ basis.T, np.eye(basis.shape[0]), atol=1e-12)
        for x in inter:  # in both spans
            for M in (A, B):
                coef = np.linalg.lstsq(M.T, x, rcond=None)[0]
                np.testing.assert_allclose(M.T @ coef, x, atol=1e-9)


@pytest.mark.parametrize(
    "S, c, message",
    [
        (np.zeros((1, 6)), None, r"compliance_from_screws: S\[0\] is zero"),
        (np.r_[np.nan, 0, 0, 0, 0, 1.0], None, r"compliance_from_screws: S: entry"),
        (np.eye(6)[:2], [1.0, 0.0], r"c\[1\] = 0.000000; expected c_i > 0"),
        (np.eye(6)[:2], [1.0], r"c has 1 entries for 2 screws"),
        (np.ones((7, 6)), None, r"expected 1 to 6 screws, got 7"),
        (np.ones((2, 5)), None, r"expected shape \(m, 6\), got \(2, 5\)"),
        (np.vstack([np.eye(6)[:2], np.eye(6)[0] + np.eye(6)[1]]), None, r"linearly dependent"),
    ],
)
def test_bad_screws_raise_value_error(S, c, message):
    with pytest.raises(ValueError, match=message):
        core.compliance_from_screws(S, c)


def test_bad_primitive_input_raises():
    with pytest.raises(ValueError, match="screws_plane: v1 and v2 are parallel"):
        core.screws_plane([1.0, 0, 0], [2.0, 0, 0], np.zeros(3))
    with pytest.raises(ValueError, match="screws_line: s is zero"):
        core.screws_line(np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="compliance_change_frame: C: not symmetric"):
        core.compliance_change_frame(np.triu(np.ones((6, 6))), np.eye(4))
