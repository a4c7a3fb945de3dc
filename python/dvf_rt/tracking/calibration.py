"""Registration of the imaging frame to the robot's world, and the imaging pipeline's stamp
error, from procedures a user runs before a tracked run (docs/environment.md).

Registration: the tool tip touches a point the imaging tracks at several poses; the tip in the
world (the arm's forward kinematics) and the point in the image give pairs p_W = X_WI p_I,
solved by the SVD of their cross-covariance (Arun, Huang and Blostein 1987) with its residual.

Stamp error: the robot moves a tracked point along a known trajectory x(t) while the pipeline
images it; its stamped frames x_I(t_s) lag the truth by the unknown delta when
t_s = t_acquired + delta. delta minimises the squared distance between the frames and x(t_s -
delta): scanned on a grid, then refined by a parabola through the best three."""

from __future__ import annotations

import numpy as np


def register_points(p_W: np.ndarray, p_I: np.ndarray) -> tuple[np.ndarray, float]:
    """(X_WI 4x4, residual RMS [m]) of the rigid transform taking p_I to p_W, (n, 3) each,
    n >= 3 not on a line; ValueError otherwise."""
    p_W, p_I = np.asarray(p_W, float), np.asarray(p_I, float)
    if p_W.shape != p_I.shape or p_W.ndim != 2 or p_W.shape[1] != 3 or len(p_W) < 3:
        raise ValueError(
            f"register_points: shapes {p_W.shape} and {p_I.shape}; expected two (n >= 3, 3)"
        )
    c_W, c_I = p_W.mean(0), p_I.mean(0)
    H = (p_I - c_I).T @ (p_W - c_W)
    U, S, Vt = np.linalg.svd(H)
    if S[1] < 1e-9 * max(S[0], 1e-300):
        raise ValueError("register_points: the points lie on a line; touch at least 3 spread")
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    X = np.eye(4)
    X[:3, :3] = R
    X[:3, 3] = c_W - R @ c_I
    residual = p_W - (p_I @ R.T + X[:3, 3])
    return X, float(np.sqrt(np.mean(np.sum(residual**2, axis=1))))


def estimate_stamp_offset(
    t_known: np.ndarray,
    x_known: np.ndarray,
    t_stamped: np.ndarray,
    x_seen: np.ndarray,
    span: float = 0.2,
    step: float = 0.001,
) -> float:
    """delta [s] in [-span, span] such that the frames x_seen (n, d) stamped at t_stamped best
    match the known motion x_known (m, d) sampled at t_known, at t_stamped - delta."""
    t_known, x_known = np.asarray(t_known, float), np.asarray(x_known, float)
    t_stamped, x_seen = np.asarray(t_stamped, float), np.asarray(x_seen, float)
    if x_known.ndim == 1:
        x_known, x_seen = x_known[:, None], x_seen[:, None]

    def cost(delta: float) -> float:
        t = t_stamped - delta
        inside = (t >= t_known[0]) & (t <= t_known[-1])
        if inside.sum() < 3:
            return np.inf
        ref = np.stack(
            [np.interp(t[inside], t_known, x_known[:, j]) for j in range(x_known.shape[1])], 1
        )
        return float(np.mean(np.sum((x_seen[inside] - ref) ** 2, axis=1)))

    grid = np.arange(-span, span + step / 2, step)
    costs = np.array([cost(d) for d in grid])
    i = int(np.clip(np.argmin(costs), 1, len(grid) - 2))
    c0, c1, c2 = costs[i - 1 : i + 2]
    curvature = c0 - 2 * c1 + c2
    shift = 0.5 * (c0 - c2) / curvature if curvature > 0 else 0.0
    return float(grid[i] + np.clip(shift, -1.0, 1.0) * step)
