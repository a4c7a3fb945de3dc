"""Reference search on moving constraints (eqs. 12-15).

Oracles: a dense brute-force search refined by scipy for curves, scipy's constrained
minimisation for foot points, central differences through scipy's logm for V_t and V_d.
"""

import numpy as np
import pytest
from conftest import fd_spatial
from scipy.optimize import minimize, minimize_scalar
from scipy.spatial.transform import Rotation

from dvf_rt import core


def dist(curve, lam, t, g):
    X = core.se3_log(np.linalg.inv(curve.pose(lam, t)) @ g)
    return 0.5 * np.sqrt(2 * X[:3] @ X[:3] + X[3:] @ X[3:])


def brute_force(curve, t, g, n=4000):
    lams = np.linspace(curve.lambda_min, curve.lambda_max, n, endpoint=not curve.periodic)
    d = np.array([dist(curve, lam, t, g) for lam in lams])
    step = lams[1] - lams[0]
    best = (None, np.inf)
    # refine every grid minimum: two basins may be nearly as deep
    for i in np.flatnonzero((d <= np.roll(d, 1)) & (d <= np.roll(d, -1))):
        lo, hi = lams[i] - step, lams[i] + step
        if not curve.periodic:
            lo, hi = max(lo, curve.lambda_min), min(hi, curve.lambda_max)
        res = minimize_scalar(
            lambda lam: dist(curve, lam, t, g),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-12},
        )
        best = min(best, (res.x, res.fun), key=lambda r: r[1])
    # a polyline's minimum may sit on a vertex (a kink), which the refinement only nears
    for lam in np.arange(np.ceil(curve.lambda_min), curve.lambda_max + 0.5):
        best = min(best, (lam, dist(curve, lam, t, g)), key=lambda r: r[1])
    return best


def random_pose(rng, scale):
    return core.se3_exp(np.r_[rng.uniform(-0.5, 0.5, 3), rng.uniform(-scale, scale, 3)])


def random_polyline(rng, n, closed):
    pts = [random_pose(rng, 0.05) for _ in range(n)]
    return core.PolylineCurve(np.array(pts), closed=closed, amplitude=[0.0, 0.002, 0.001], w=3.0)


CURVES = {
    "circle": lambda rng: core.CircleCurve(
        rng.uniform(-0.01, 0.01, 3), rng.normal(size=3), 0.02, 0.005, 5.0
    ),
    "open polyline": lambda rng: random_polyline(rng, 5, closed=False),
    "closed polyline": lambda rng: random_polyline(rng, 6, closed=True),
}


# ---- holonomic ------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", sorted(CURVES))
def test_nearest_point_matches_brute_force(kind, rng):
    for _ in range(8):
        curve = CURVES[kind](rng)
        t = rng.uniform(0, 2)
        g = random_pose(rng, 0.05)
        ref = core.CurveSearch(curve).initialize(g, t)
        lam, d = brute_force(curve, t, g)
        assert ref.distance <= d + 1e-12, (ref.lam, lam)
        assert ref.distance == pytest.approx(d, abs=1e-9)
        assert ref.distance == pytest.approx(dist(curve, ref.lam, t, g), rel=1e-14)
        np.testing.assert_allclose(ref.X_WD, curve.pose(ref.lam, t), atol=1e-15)


@pytest.mark.parametrize("kind", sorted(CURVES))
def test_V_t_and_V_d_are_derivatives_of_g_r(kind, rng):
    curve = CURVES[kind](rng)
    for lam, t in [(0.3, 0.1), (1.7, 0.9), (2.2, 1.3)]:
        V_t = fd_spatial(lambda s, t=t: curve.pose(s, t), lam, 1e-5)
        V_d = fd_spatial(lambda s, lam=lam: curve.pose(lam, s), t, 1e-5)
        np.testing.assert_allclose(curve.tangent(lam, t), V_t, atol=1e-8)
        np.testing.assert_allclose(curve.velocity(lam, t), V_d, atol=1e-8)


def test_search_reports_V_t_and_V_d_at_the_minimiser(rng):
    curve = CURVES["circle"](rng)
    g = random_pose(rng, 0.03)
    ref = core.CurveSearch(curve).initialize(g, 0.4)
    np.testing.assert_allclose(ref.V_t, curve.tangent(ref.lam, 0.4), atol=0)
    np.testing.assert_allclose(ref.V_WD, curve.velocity(ref.lam, 0.4), atol=0)


def test_tracking_is_continuous_and_agrees_with_global_search(rng):
    curve = core.CircleCurve([0.0, 0, 0], [0.1, 0.2, 1.0], 0.02, 0.005, 5.0)
    search = core.CurveSearch(curve)
    lams, evals = [], []
    for k in range(400):
        t = k * 0.005
        X = np.r_[
            0.2 * np.sin(t), 0.1, 0.3 * t, 0.025 * np.cos(2 * t), 0.025 * np.sin(2 * t), 0.003
        ]
        g = core.se3_exp(X)
        ref = search.update(g, t)
        fresh = core.CurveSearch(curve).initialize(g, t)
        assert ref.distance == pytest.approx(fresh.distance, abs=1e-12)
        lams.append(ref.lam)
        evals.append(ref.evaluations)
    steps = np.abs(np.angle(np.exp(1j * np.diff(lams))))
    assert steps.max() < 0.05  # the tool turns 0.01 rad per cycle around the circle
    assert max(evals[1:]) <= 64 and np.median(evals[1:]) <= 12


def u_shape():
    """Open U: bottom y = 0, side x = 1, top y = 1; constant orientation."""
    pts = []
    for x, y in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]:
        g = np.eye(4)
        g[:3, 3] = [x, y, 0.0]
        pts.append(g)
    return core.PolylineCurve(np.array(pts))


def test_local_search_keeps_the_near_branch():
    curve = u_shape()
    search = core.CurveSearch(curve)
    g = np.eye(4)
    for y in np.linspace(0.3, 0.6, 31):  # the top branch becomes the nearer one at y > 0.5
        g[:3, 3] = [0.2, y, 0.0]
        ref = search.update(g, 0.0)
        assert 0.0 <= ref.lam <= 1.0
        assert ref.distance == pytest.approx(0.5 * y, abs=1e-12)
    far = core.CurveSearch(curve).initialize(g, 0.0)
    assert 2.0 <= far.lam <= 3.0
    assert far.distance == pytest.approx(0.5 * 0.4, abs=1e-12)


def test_open_curve_end_and_flat_norm_are_flagged():
    curve = u_shape()
    g = np.eye(4)
    g[:3, 3] = [-0.5, -0.1, 0.0]
    ref = core.CurveSearch(curve).initialize(g, 0.0)
    assert ref.lam == 0.0 and ref.status & core.Status.AT_BOUNDARY

    class Ring(core.Curve):  # points of a circle, all with the same orientation
        def __init__(self):
            super().__init__(0.0, 2 * np.pi, True)

        def pose(self, lam, t):
            g = np.eye(4)
            g[:3, 3] = [0.02 * np.cos(lam), 0.02 * np.sin(lam), 0.0]
            return g

    ring = Ring()
    search = core.CurveSearch(ring)
    ref = search.initialize(np.eye(4), 0.0)  # at the centre every lambda is as near
    assert ref.status & core.Status.NON_UNIQUE
    assert ref.distance == pytest.approx(0.01, abs=1e-15)
    again = search.update(np.eye(4), 0.0)
    assert again.status & core.Status.NON_UNIQUE
    assert again.lam == ref.lam  # the warm minimiser is kept


def test_python_defined_curve():
    class Circle(core.Curve):
        def __init__(self):
            super().__init__(0.0, 2 * np.pi, True)

        def pose(self, lam, t):
            g = np.eye(4)
            g[:3, :3] = Rotation.from_rotvec([0, 0, lam]).as_matrix()
            g[:3, 3] = (0.02 + 0.005 * np.sin(5 * t)) * g[:3, 0]
            return g

    mine = Circle()
    builtin = core.CircleCurve([0.0, 0, 0], [0, 0, 1.0], 0.02, 0.005, 5.0)
    g = core.se3_exp(np.array([0.1, -0.2, 1.0, 0.02, 0.01, 0.004]))
    a = core.CurveSearch(mine).initialize(g, 0.7)
    b = core.CurveSearch(builtin).initialize(g, 0.7)
    assert a.lam == pytest.approx(b.lam, abs=1e-9)
    np.testing.assert_allclose(a.V_t, b.V_t, atol=1e-9)  # default finite differences
    np.testing.assert_allclose(a.V_WD, b.V_WD, atol=1e-9)


def test_curve_bad_input():
    with pytest.raises(ValueError, match="CircleCurve: dr must be finite with \\|dr\\| < r0"):
        core.CircleCurve([0, 0, 0.0], [0, 0, 1.0], 0.01, 0.02)
    with pytest.raises(ValueError, match="PolylineCurve: needs 2 to 64 waypoints"):
        core.PolylineCurve(np.eye(4)[None])
    flip = np.diag([1.0, -1.0, -1.0, 1.0])
    with pytest.raises(ValueError, match="geodesic is not unique at pi"):
        core.PolylineCurve(np.array([np.eye(4), flip]))
    with pytest.raises(ValueError, match=r"CurveSearch.update: g: entry \(0, 0\) is nan"):
        core.CurveSearch(u_shape()).update(np.full((4, 4), np.nan), 0.0)


# ---- non-holonomic --------------------------------------------------------------------------


class Wavy(core.Surface):
    """A user surface: z = a sin(k x) sin(w t), given by value() only. Its curvature radius,
    1 / (a k^2) = 0.2 m, exceeds the tool's distance, so the foot point is unique."""

    def value(self, x, t):
        return x[2] - 0.002 * np.sin(50 * x[0]) * np.sin(4 * t)


def ellipsoid():
    R = Rotation.from_rotvec([0.2, -0.1, 0.4]).as_matrix()
    return core.Ellipsoid([0.001, 0.0, -0.002], R, [0.02, 0.015, 0.01], [0.003, 0.002, 0.001], 5.0)


SURFACES = {
    "sphere": lambda: core.Sphere([0.001, -0.002, 0.0], 0.015, 0.005, 5.0),
    "plane": lambda: core.MovingPlane([0.0, 0, 0.01], [0.1, 0.2, 1.0], 0.003, 7.0),
    "ellipsoid": ellipsoid,
    "implicit": Wavy,
}


def tool_pose(rng, scale=0.03):
    return core.se3_exp(np.r_[rng.uniform(-1, 1, 3), rng.uniform(-scale, scale, 3)])


def foot_oracle(surface, p, t, x0):
    res = minimize(
        lambda x: np.sum((x - p) ** 2),
        x0,
        method="SLSQP",
        constraints=[{"type": "eq", "fun": lambda x: surface.value(x, t)}],
        options={"ftol": 1e-16, "maxiter": 200},
    )
    return res.x


@pytest.mark.parametrize("kind", sorted(SURFACES))
def test_surface_reference_lies_on_the_surface_with_normal_z(kind, rng):
    surface = SURFACES[kind]()
    tracker = core.SurfaceTracker(surface)
    for k in range(10):
        t = 0.05 * k
        g = tool_pose(rng)
        ref = tracker.update(g, t)
        assert ref.status == core.Status.OK
        p_d, z = ref.X_WD[:3, 3], ref.X_WD[:3, 2]
        assert abs(surface.value(p_d, t)) < 1e-12
        grad = surface.gradient(p_d, t)
        np.testing.assert_allclose(z, grad / np.linalg.norm(grad), atol=1e-7)
        np.testing.assert_allclose(ref.X_WD[:3, :3].T @ ref.X_WD[:3, :3], np.eye(3), atol=1e-14)
        # the foot point is the nearest surface point (the tool lies on the normal line)
        expected = foot_oracle(surface, g[:3, 3], t, p_d + 1e-4)
        np.testing.assert_allclose(p_d, expected, atol=1e-7)


@pytest.mark.parametrize("kind", sorted(SURFACES))
def test_roll_is_the_nearest_to_the_tool(kind, rng):
    surface = SURFACES[kind]()
    for _ in range(5):
        g = tool_pose(rng)
        ref = core.SurfaceTracker(surface).update(g, 0.3)
        R, R_d = g[:3, :3], ref.X_WD[:3, :3]

        def angle(theta, R=R, R_d=R_d):
            Rz = Rotation.from_rotvec([0, 0, theta]).as_matrix()
            return np.linalg.norm(Rotation.from_matrix((R_d @ Rz).T @ R).as_rotvec())

        thetas = np.linspace(-np.pi, np.pi, 3601)
        best = thetas[np.argmin([angle(th) for th in thetas])]
        assert abs(best) <= 2e-3
        assert angle(0.0) <= min(angle(th) for th in thetas) + 1e-12


def test_tool_along_the_normal_keeps_its_rotation():
    sphere = core.Sphere([0.0, 0, 0], 0.015, 0.005, 5.0)
    R = Rotation.from_rotvec([0.4, -0.3, 0.8]).as_matrix()
    g = np.eye(4)
    g[:3, :3] = R
    g[:3, 3] = 0.03 * R[:, 2]
    ref = core.SurfaceTracker(sphere).update(g, 0.1)
    np.testing.assert_allclose(ref.X_WD[:3, :3], R, atol=1e-15)


def test_sphere_and_plane_V_d_are_analytic(rng):
    c = np.array([0.001, -0.002, 0.0])
    sphere = core.Sphere(c, 0.015, 0.005, 5.0)
    for t in (0.0, 0.2, 0.77):
        g = tool_pose(rng)
        ref = core.SurfaceTracker(sphere).update(g, t)
        n = (g[:3, 3] - c) / np.linalg.norm(g[:3, 3] - c)
        rdot = 0.005 * 5.0 * np.cos(5.0 * t)
        np.testing.assert_allclose(ref.V_WD, np.r_[0, 0, 0, rdot * n], atol=1e-12)
    n = np.array([0.1, 0.2, 1.0]) / np.linalg.norm([0.1, 0.2, 1.0])
    plane = core.MovingPlane([0.0, 0, 0.01], n, 0.003, 7.0)
    ref = core.SurfaceTracker(plane).update(tool_pose(rng), 0.4)
    np.testing.assert_allclose(ref.V_WD, np.r_[0, 0, 0, 0.003 * 7 * np.cos(2.8) * n], atol=1e-12)


@pytest.mark.parametrize("kind", sorted(SURFACES))
def test_V_d_is_the_time_derivative_of_g_d(kind, rng):
    """V_d is d/dt g_d with the tool held (eq. 12), at many poses and times: in closed form for
    the sphere, the plane and the ellipsoid (whose normal turns as it deforms: the implicit
    derivative of the foot point and the swing's rate), by the tracker's own time
    differentiation for the value-only surface. Poses whose projection is flagged are left
    out: the oracle differentiates the same unconverged foot."""
    surface = SURFACES[kind]()
    checked = 0
    for _ in range(20):
        g, t = tool_pose(rng, 0.02), rng.uniform(0.0, 1.0)
        ref = core.SurfaceTracker(surface).update(g, t)
        if ref.status != core.Status.OK:
            continue

        def g_d(s, g=g):
            return core.SurfaceTracker(surface).update(g, s).X_WD

        np.testing.assert_allclose(ref.V_WD, fd_spatial(g_d, t, 1e-6), atol=1e-7)
        checked += 1
    assert checked >= 15


def test_ellipsoid_V_d_turns_with_the_normal(rng):
    """The breathing ellipsoid's normal turns: V_d has a rotation part, and it is the rate of
    R_d (not zero, as a fixed-normal closed form would give)."""
    g = core.se3_exp(np.r_[0.3, -0.2, 0.1, 0.012, 0.009, 0.011])
    ref = core.SurfaceTracker(SURFACES["ellipsoid"]()).update(g, 0.3)
    assert ref.status == core.Status.OK
    assert np.linalg.norm(ref.V_WD[:3]) > 1e-3


def test_screws_are_the_sphere_set_at_g_d(rng):
    ref = core.SurfaceTracker(SURFACES["ellipsoid"]()).update(tool_pose(rng), 0.2)
    np.testing.assert_allclose(ref.screws, core.screws_surface(ref.X_WD), atol=0)


def test_degenerate_geometry_is_flagged():
    sphere = core.Sphere([0.0, 0, 0], 0.015)
    g = np.eye(4)
    g[:3, :3] = Rotation.from_rotvec([0.3, 0, 0]).as_matrix()
    ref = core.SurfaceTracker(sphere).update(g, 0.0)  # tool at the centre
    assert ref.status & core.Status.DEGENERATE_NORMAL
    np.testing.assert_allclose(ref.X_WD[:3, :3], g[:3, :3], atol=1e-15)  # tool axis as normal
    np.testing.assert_allclose(ref.X_WD[:3, 3], 0.015 * g[:3, 2], atol=1e-15)

    flipped = np.diag([1.0, -1.0, -1.0, 1.0])  # tool axis -z, above the plane z = 0
    flipped[2, 3] = 0.01
    ref = core.SurfaceTracker(core.MovingPlane([0, 0, 0.0], [0, 0, 1.0])).update(flipped, 0.0)
    assert ref.status & core.Status.ROLL_AMBIGUOUS
    np.testing.assert_allclose(ref.X_WD[:3, 2], [0, 0, 1.0], atol=1e-15)
    assert np.linalg.det(ref.X_WD[:3, :3]) == pytest.approx(1.0)

    class NoZeroSet(core.Surface):
        def value(self, x, t):
            return x @ x + 1.0

    ref = core.SurfaceTracker(NoZeroSet()).update(np.eye(4), 0.0)
    assert ref.status & core.Status.NOT_CONVERGED
    assert np.isfinite(ref.X_WD).all()

    class DoubleRoot(core.Surface):  # z^2 = 0: the gradient vanishes on the surface
        def value(self, x, t):
            return x[2] ** 2

        def gradient(self, x, t):
            return np.array([0.0, 0.0, 2 * x[2]])

        def hessian(self, x, t):
            return np.diag([0.0, 0.0, 2.0])

    g = np.eye(4)
    g[2, 3] = 0.01
    ref = core.SurfaceTracker(DoubleRoot()).update(g, 0.0)
    assert ref.status & core.Status.ILL_CONDITIONED_NORMAL


def test_surface_bad_input():
    with pytest.raises(ValueError, match=r"Sphere: dr must be finite with \|dr\| < r0"):
        core.Sphere([0, 0, 0.0], 0.01, -0.01)
    with pytest.raises(ValueError, match=r"Sphere: w must be finite \[rad/s\]; got nan"):
        core.Sphere([0, 0, 0.0], 0.01, 0.0, float("nan"))
    with pytest.raises(ValueError, match=r"Sphere: r0 must be finite and > 0 \[m\]"):
        core.Sphere([0, 0, 0.0], 0.0, 0.0, 5.0)
    with pytest.raises(ValueError, match="Ellipsoid: R: not a rotation"):
        core.Ellipsoid([0, 0, 0.0], 2 * np.eye(3), [1.0, 1, 1])
    with pytest.raises(ValueError, match="Ellipsoid: semi-axes"):
        core.Ellipsoid([0, 0, 0.0], np.eye(3), [1.0, 1, 1], [0.0, 2.0, 0])
    with pytest.raises(ValueError, match="MovingPlane: normal must be non-zero"):
        core.MovingPlane([0, 0, 0.0], [0, 0, 0.0])
    with pytest.raises(ValueError, match=r"SurfaceTracker.update: g: expected shape \(4, 4\)"):
        core.SurfaceTracker(core.Sphere([0, 0, 0.0], 0.01)).update(np.eye(3), 0.0)


def reference_rate_by_finite_differences(surface, g, t, h=1e-5):
    """(d g_d/dt) g_d^-1 with the tool held, by the 5-point stencil on log(g_d(t+s) g_d(t)^-1)
    of fresh trackers (no warm start shared with the one under test)."""

    def g_d(s):
        return core.SurfaceTracker(surface).update(g, t + s).X_WD

    inv = core.se3_inv(g_d(0.0))
    Y = {s: core.se3_log(g_d(s * h) @ inv) for s in (-2, -1, 1, 2)}
    return (8 * (Y[1] - Y[-1]) - (Y[2] - Y[-2])) / (12 * h)


@pytest.mark.parametrize(
    "surface",
    [
        core.Sphere([0.001, -0.002, 0.0], 0.015, 0.005, 40.0),
        core.MovingPlane([0.0, 0.0, 0.01], [0.3, -0.1, 1.0], 0.003, 30.0),
        core.MeasuredSurface(
            "sphere", 0.05, [0.0, 0.0, 0.0, 0.015], [0, 0, 0, 0.2], [0, 0, 0, -3.0]
        ),
        core.MeasuredSurface(
            "plane",
            0.05,
            [0, 0, 0.01, 0.2, 0.0, 1.0],
            [0.01, 0, 0.02, 0, 0, 0],
            [0, 0.5, 0, 0, 0, 0],
        ),
        # the centre moves: the normal turns
        core.MeasuredSurface(
            "sphere", 0.05, [0.0, 0.0, 0.0, 0.015], [0.02, 0, 0.01, 0.2], [0, 0, 0, -3.0]
        ),
        # the normal turns
        core.MeasuredSurface(
            "plane",
            0.05,
            [0, 0, 0.01, 0.2, 0.0, 1.0],
            [0.01, 0, 0.02, 0.5, -0.3, 0.1],
            [0, 0.5, 0, 1.0, 0, 0],
        ),
        core.Ellipsoid([0, 0, 0], np.eye(3), [0.02, 0.016, 0.015], [0.002, 0.002, 0.003], 5.0),
        core.MeasuredSurface(
            "ellipsoid",
            0.05,
            [0, 0, 0, 0.02, 0.016, 0.015, 1, 0, 0, 0],
            [0, 0, 0, 0.01, -0.02, 0.03, 0, 0, 0, 0],
            [0, 0, 0, -0.5, 0.2, 0.1, 0, 0, 0, 0],
        ),
        # the centre moves and the axes turn: V_d by the numerical path
        core.MeasuredSurface(
            "ellipsoid",
            0.05,
            [0, 0, 0, 0.02, 0.016, 0.015, 1, 0, 0, 0],
            [0.01, 0, 0, 0.01, -0.02, 0.03, 0, 0.3, 0, 0],
            [0, 0, 0, -0.5, 0.2, 0.1, 0, 0, 0, 0],
        ),
    ],
    ids=[
        "sphere",
        "plane",
        "measured-sphere",
        "measured-plane",
        "moving-centre",
        "turning-plane",
        "ellipsoid",
        "measured-ellipsoid",
        "moving-ellipsoid",
    ],
)
def test_reference_velocity_agrees_with_a_finite_difference_in_time(surface, rng):
    for _ in range(5):
        g = core.se3_exp(np.r_[rng.uniform(-0.3, 0.3, 3), rng.uniform(-0.01, 0.01, 2), 0.02])
        t = rng.uniform(0.0, 0.2)
        V_d = core.SurfaceTracker(surface).update(g, t).V_WD
        np.testing.assert_allclose(
            V_d,
            reference_rate_by_finite_differences(surface, g, t),
            atol=1e-7 * max(1.0, np.abs(V_d).max()),
        )


@pytest.mark.parametrize("p", [[1e300, 0.0, 0.0], [1e300, -1e300, 0.0], [3e307, 3e307, 3e307]])
def test_a_tool_far_beyond_overflow_still_gets_the_foot_on_the_sphere(p):
    """|p - c| overflows a plain norm: the reference stays on the surface, along p's direction
    (it was the centre, with status OK)."""
    sphere = core.Sphere([0.0, 0.0, 0.0], 0.015, 0.005, 5.0)
    g = np.eye(4)
    g[:3, 3] = p
    ref = core.SurfaceTracker(sphere).update(g, 0.0)
    foot = ref.X_WD[:3, 3]
    assert np.linalg.norm(foot) == pytest.approx(0.015, rel=1e-12)
    direction = np.array(p) / 1e300  # scaled, so that its norm does not overflow
    np.testing.assert_allclose(foot / 0.015, direction / np.linalg.norm(direction), atol=1e-12)


def test_extrapolate_is_the_second_order_taylor_polynomial_and_refuses_bad_states(rng):
    # the oracle: environment_t's comment, p(t) = p + dp h + ddp h^2 / 2, h = t - t_env
    for kind, (_, n) in core.environment_kinds().items():
        p, dp, ddp = rng.uniform(0.5, 1.0, n), rng.normal(size=n), rng.normal(size=n)
        h = rng.uniform(-0.1, 0.1)
        np.testing.assert_allclose(
            core.extrapolate(kind, 2.0, p, dp, ddp, 2.0 + h),
            p + dp * h + ddp * h * h / 2,
            rtol=1e-13,
            err_msg=kind,
        )
    with pytest.raises(ValueError, match="takes 4 values"):
        core.extrapolate("sphere", 0.0, [0, 0, 0], [0, 0, 0], [0, 0, 0], 0.1)
    with pytest.raises(ValueError, match="not one of"):
        core.extrapolate("torus", 0.0, [0, 0, 0, 1], [0] * 4, [0] * 4, 0.1)
    with pytest.raises(ValueError, match="finite time"):
        core.extrapolate("sphere", 0.0, [0, 0, 0, 1], [0] * 4, [0] * 4, float("nan"))


def test_measured_params_add_the_third_derivative_from_the_state_before(rng):
    # the oracle: docs/math.md, p''' = (ddp - ddp_before) / apart when 0 < apart <= JERK_SPAN
    span = core.MeasuredEnvironment.JERK_SPAN
    for kind, (_, n) in core.environment_kinds().items():
        env = core.MeasuredEnvironment()
        p, dp = rng.uniform(0.5, 1.0, n), rng.normal(size=n)
        dd0, dd1 = rng.normal(size=n), rng.normal(size=n)
        for apart, jerk in [(1e-3, (dd1 - dd0) / 1e-3), (span * 1.01, np.zeros(n))]:
            assert env.set_state(kind=kind, t_env=1.0, params=p, dparams=dp, ddparams=dd0)
            assert env.set_state(kind=kind, t_env=1.0 + apart, params=p, dparams=dp, ddparams=dd1)
            h = 0.004
            np.testing.assert_allclose(
                env.params(1.0 + apart + h),
                p + dp * h + dd1 * h * h / 2 + jerk * h**3 / 6,
                rtol=1e-12,
                err_msg=f"{kind}, {apart} s apart",
            )
    with pytest.raises(ValueError, match="finite time"):
        env.params(float("inf"))
