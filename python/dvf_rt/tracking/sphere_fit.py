"""A sphere fitted to noisy surface points, with the covariance of its parameters."""

from __future__ import annotations

import numpy as np


def fit_sphere(points: np.ndarray, sigma: float, iterations: int = 5):
    """(cx, cy, cz, r) [m] minimising the points' squared distances to the sphere, and their
    covariance sigma^2 (J^T J)^-1 [m^2] (J the distances' Jacobian at the fit): with N points
    spread over a cap the parameters' noise is about sigma / sqrt(N) times the cap's
    conditioning. Starts from the algebraic fit |p|^2 = 2 p.c + r^2 - |c|^2; Gauss-Newton.
    ValueError for fewer than 4 points or points that fix no sphere."""
    p = np.asarray(points, float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 4:
        raise ValueError(f"fit_sphere: points of shape {p.shape}, expected (n >= 4, 3)")
    A = np.c_[2 * p, np.ones(len(p))]
    sol, *_ = np.linalg.lstsq(A, (p * p).sum(1), rcond=None)
    c = sol[:3]
    r2 = sol[3] + c @ c
    if not r2 > 0:
        raise ValueError("fit_sphere: the points fix no sphere")
    x = np.r_[c, np.sqrt(r2)]
    for _ in range(iterations):
        d = p - x[:3]
        dist = np.linalg.norm(d, axis=1)
        J = np.c_[-d / dist[:, None], -np.ones(len(p))]
        step, *_ = np.linalg.lstsq(J, -(dist - x[3]), rcond=None)
        x = x + step
    d = p - x[:3]
    dist = np.linalg.norm(d, axis=1)
    J = np.c_[-d / dist[:, None], -np.ones(len(p))]
    return x, sigma * sigma * np.linalg.inv(J.T @ J)
