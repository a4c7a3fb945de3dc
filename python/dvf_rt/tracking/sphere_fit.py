"""A sphere fitted to noisy surface points, with the covariance of its parameters."""

from __future__ import annotations

import numpy as np


def fit_sphere(points: np.ndarray, sigma: float, tolerance: float = 1e-9, iterations: int = 10):
    """(cx, cy, cz, r) [m] minimising the points' squared distances to the sphere, and their
    covariance sigma^2 (J^T J)^-1 [m^2] (J the distances' Jacobian at the fit): with N points
    spread over a cap the parameters' noise is about sigma / sqrt(N) times the cap's
    conditioning. Starts from the algebraic fit |p|^2 = 2 p.c + r^2 - |c|^2; Gauss-Newton on
    the 4x4 normal equations until a step is below `tolerance` [m] (at most `iterations`).
    ValueError for fewer than 4 points or points that fix no sphere."""
    p = np.asarray(points, float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 4:
        raise ValueError(f"fit_sphere: points of shape {p.shape}, expected (n >= 4, 3)")
    A = np.empty((len(p), 4))
    A[:, :3], A[:, 3] = 2 * p, 1.0
    try:
        sol = np.linalg.solve(A.T @ A, A.T @ np.einsum("ij,ij->i", p, p))
    except np.linalg.LinAlgError:
        sol = np.full(4, np.nan)  # coplanar or coincident points: no sphere
    r2 = sol[3] + sol[:3] @ sol[:3]
    if not r2 > 0:
        raise ValueError("fit_sphere: the points fix no sphere")
    x = np.empty(4)
    x[:3], x[3] = sol[:3], np.sqrt(r2)
    J = np.empty((len(p), 4))  # d dist_i / d x, and the residual dist_i - r
    J[:, 3] = -1.0
    for _ in range(iterations):
        residual = _jacobian(p, x, J)
        step = np.linalg.solve(J.T @ J, -(J.T @ residual))
        x += step
        if np.abs(step).max() < tolerance:
            break
    _jacobian(p, x, J)
    return x, sigma * sigma * np.linalg.inv(J.T @ J)


def _jacobian(p: np.ndarray, x: np.ndarray, J: np.ndarray) -> np.ndarray:
    """Fills J's first three columns with d dist_i / d c = -(p_i - c) / dist_i at x; returns
    the residuals dist_i - r."""
    d = p - x[:3]
    dist = np.sqrt(np.einsum("ij,ij->i", d, d))
    J[:, :3] = -d / dist[:, None]
    return dist - x[3]
