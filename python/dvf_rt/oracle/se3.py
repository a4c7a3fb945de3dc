"""SE(3) in plain numpy (MATH.md conventions): twists (omega, v), rotation first; 4x4 poses."""

from __future__ import annotations

import numpy as np


def hat(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def cross(a, b) -> np.ndarray:
    """a x b of two 3-vectors, written out: np.cross's general machinery costs several times
    this on a single pair (the oracles call it in every joint's recursion)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def so3_exp(w: np.ndarray) -> np.ndarray:
    """Rodrigues' formula (eq. 3); complex w too (for complex-step derivatives)."""
    th = np.sqrt(w @ w)
    W = hat(w)
    if abs(th) < 1e-8:
        return np.eye(3) + W + 0.5 * W @ W
    return np.eye(3) + (np.sin(th) / th) * W + ((1.0 - np.cos(th)) / th**2) * (W @ W)


def exp(X: np.ndarray) -> np.ndarray:
    """exp of the twist X = (omega, v) (eq. 5)."""
    w, v = X[:3], X[3:]
    th = np.sqrt(w @ w)
    W = hat(w)
    if th < 1e-8:
        V = np.eye(3) + 0.5 * W + W @ W / 6.0
    else:
        V = np.eye(3) + ((1.0 - np.cos(th)) / th**2) * W + ((th - np.sin(th)) / th**3) * (W @ W)
    g = np.eye(4)
    g[:3, :3] = so3_exp(w)
    g[:3, 3] = V @ v
    return g


def log(g: np.ndarray) -> np.ndarray:
    """The twist (psi, q) with exp(psi, q) = g, |psi| < pi (eq. 20)."""
    R, p = g[:3, :3], g[:3, 3]
    c = np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0)
    a = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = 0.5 * np.sqrt(a @ a)
    th = np.arctan2(s, c)
    psi = 0.5 * a * (th / s if s > 1e-12 else 1.0 + th**2 / 6.0)
    W = hat(psi)
    if th < 1e-6:
        V_inv = np.eye(3) - 0.5 * W + W @ W / 12.0
    else:
        V_inv = (
            np.eye(3)
            - 0.5 * W
            + (1.0 - th * np.sin(th) / (2.0 * (1.0 - np.cos(th)))) / th**2 * W @ W
        )
    return np.r_[psi, V_inv @ p]


def inverse(g: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = g[:3, :3].T
    out[:3, 3] = -g[:3, :3].T @ g[:3, 3]
    return out


def adjoint(g: np.ndarray) -> np.ndarray:
    """Ad_g, V^s = Ad_g V^b (eq. 7)."""
    R, p = g[:3, :3], g[:3, 3]
    A = np.zeros((6, 6))
    A[:3, :3] = A[3:, 3:] = R
    A[3:, :3] = hat(p) @ R
    return A
