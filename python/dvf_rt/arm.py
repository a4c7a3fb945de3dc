"""The arm the fixture acts on: its model (URDF -> KDL, with the limits a URDF lacks) and the
twist-to-joints solve (core.ArmModel, core.TwistToJoints). The default arm is the Franka
Emika Panda (data/panda.urdf: kinematics and inertias; data/panda_limits.json: the maker's
acceleration and jerk limits and where they come from)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import core

DATA = Path(__file__).resolve().parent / "data"
PANDA_URDF = DATA / "panda.urdf"
PANDA_LIMITS = DATA / "panda_limits.json"

__all__ = [
    "INSTRUMENT_X_ET",
    "PANDA_LIMITS",
    "PANDA_URDF",
    "acceleration_capacity",
    "load_panda",
    "panda_limits",
    "panda_ready",
]


def panda_limits() -> dict:
    """data/panda_limits.json: the chain's links, the joints, the maker's acceleration and jerk
    limits, the ready pose."""
    return json.loads(PANDA_LIMITS.read_text())


def load_panda(X_ET=None):
    """The Panda from its base (panda_link0, the world W) to the hand's TCP (panda_hand_tcp,
    the flange E here) with the tool X_ET on it (default: the TCP itself)."""
    limits = panda_limits()
    arm = core.ArmModel(
        str(PANDA_URDF),
        limits["base"],
        limits["tool"],
        np.array(limits["acceleration"]),
        np.array(limits["jerk"]),
        np.eye(4) if X_ET is None else X_ET,
    )
    if arm.joint_names != limits["joints"]:
        raise ValueError(
            f"{PANDA_LIMITS}: joints {limits['joints']} are not the URDF's {arm.joint_names}"
        )
    return arm


def panda_ready() -> np.ndarray:
    """The Panda's customary start pose [rad] (the maker's examples' 'ready')."""
    return np.array(panda_limits()["ready"])


# An instrument on the Panda's hand: at the TCP, turned half a turn about x so that its z,
# the fixture's tool axis (the surface's outward normal at the reference, eq. 19), points from
# the tip back up the instrument (up, at the ready pose).
INSTRUMENT_X_ET = np.diag([1.0, -1.0, -1.0, 1.0])


def acceleration_capacity(arm, q, direction) -> float:
    """The largest acceleration [m/s^2] of the tool's tip along `direction` (world axes, its
    orientation held) that the joints' acceleration limits allow at q from rest (where the
    velocity term dJ/dt qd vanishes): the largest s with J_T qdd = s (0, R^T d) and
    |qdd_i| <= a_i. Solved exactly as a linear program in (s, the null-space coordinate) for a
    6- or 7-joint arm with a full-rank Jacobian."""
    q = np.asarray(q, float)
    d = np.asarray(direction, float)
    if d.shape != (3,) or not np.isfinite(d).all() or np.linalg.norm(d) == 0.0:
        raise ValueError(f"acceleration_capacity: direction must be a non-zero 3-vector, got {d}")
    X_WT = arm.tool_pose(q)
    J = arm.tool_jacobian(q)
    target = np.concatenate([np.zeros(3), X_WT[:3, :3].T @ (d / np.linalg.norm(d))])
    U, sv, Vt = np.linalg.svd(J)
    if sv[-1] < 1e-9 * sv[0] or J.shape[1] - 6 > 1:
        raise ValueError(
            f"acceleration_capacity: needs a full-rank Jacobian of 6 or 7 joints "
            f"(singular values {sv}, {J.shape[1]} joints)"
        )
    u = np.linalg.pinv(J) @ target  # qdd = s u + z n, n spanning the null space
    a = np.asarray(arm.acceleration, float)
    if J.shape[1] == 6:
        return float(np.min(a / np.maximum(np.abs(u), 1e-300)))
    n = Vt[-1]
    # The optimum is a vertex: two of the lines s u_i + z n_i = +-a_i meet there.
    rows = np.concatenate([np.column_stack([u, n]), -np.column_stack([u, n])])
    rhs = np.concatenate([a, a])
    best = 0.0
    for i in range(len(rows)):
        for j in range(i + 1, len(rows)):
            A = rows[[i, j]]
            if abs(np.linalg.det(A)) < 1e-12:
                continue
            s, z = np.linalg.solve(A, rhs[[i, j]])
            if s > best and np.all(rows @ (s, z) <= rhs * (1 + 1e-9)):
                best = s
    return float(best)
