"""The arm through the bindings: the Panda's tool pose and body Jacobian against the URDF
composed by hand in numpy, and the twist-to-joints solve's scale against a linear program's
optimum (scipy) over the same bounds: the largest s with J qd = s V inside them, and a second
oracle, Drake's differential inverse kinematics, on the same problem."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.optimize import linprog

from dvf_rt import core
from dvf_rt.arm import PANDA_LIMITS, PANDA_URDF, load_panda, panda_ready


def rot(axis, angle):
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def origin(joint):
    o = joint.find("origin")
    xyz = [float(v) for v in o.get("xyz", "0 0 0").split()]
    r, p, y = (float(v) for v in o.get("rpy", "0 0 0").split())
    T = np.eye(4)
    T[:3, :3] = rot([0, 0, 1], y) @ rot([0, 1, 0], p) @ rot([1, 0, 0], r)
    T[:3, 3] = xyz
    return T


def oracle_frames(q, tip="panda_hand_tcp"):
    """Each moving joint's frame and the tip's pose, composing the URDF's joints by hand."""
    joints = {j.find("child").get("link"): j for j in ET.parse(PANDA_URDF).getroot().iter("joint")}
    path, name = [], tip
    while name in joints:
        path.append(joints[name])
        name = joints[name].find("parent").get("link")
    T, axes, k = np.eye(4), [], 0
    for j in reversed(path):
        T = T @ origin(j)
        if j.get("type") == "revolute":
            axis = [float(v) for v in j.find("axis").get("xyz").split()]
            axes.append((T[:3, :3] @ axis, T[:3, 3].copy()))
            R = np.eye(4)
            R[:3, :3] = rot(axis, q[k])
            T = T @ R
            k += 1
    return axes, T


def random_poses(arm, n, seed):
    rng = np.random.default_rng(seed)
    return arm.lower + rng.uniform(0.15, 0.85, (n, arm.dof)) * (arm.upper - arm.lower)


def test_the_tool_pose_and_jacobian_are_the_urdfs():
    X_ET = np.eye(4)
    X_ET[:3, 3] = [0.0, 0.01, 0.05]
    arm = load_panda(X_ET)
    for q in random_poses(arm, 20, 3):
        axes, X_WE = oracle_frames(q)
        X_WT = X_WE @ X_ET
        np.testing.assert_allclose(arm.tool_pose(q), X_WT, atol=1e-14)
        # spatial columns (z, p x z), then to the tool's body frame: Ad_{X_WT^-1}
        J_s = np.array([np.r_[z, np.cross(p, z)] for z, p in axes]).T
        R, p = X_WT[:3, :3], X_WT[:3, 3]
        J_T = np.vstack([R.T @ J_s[:3], R.T @ (J_s[3:] - np.cross(p, J_s[:3].T).T)])
        np.testing.assert_allclose(arm.tool_jacobian(q), J_T, atol=1e-13)


def test_the_panda_carries_the_makers_limits():
    arm = load_panda()
    limits = json.loads(PANDA_LIMITS.read_text())
    assert arm.dof == 7 and arm.joint_names == limits["joints"]
    np.testing.assert_array_equal(arm.acceleration, limits["acceleration"])
    np.testing.assert_array_equal(arm.jerk, limits["jerk"])
    np.testing.assert_array_equal(arm.velocity, [2.175] * 4 + [2.61] * 3)  # the URDF's
    q = panda_ready()
    assert np.all((arm.lower < q) & (q < arm.upper))


def best_scale(J, V, lo, hi, cap):
    """max s over (qd, s): J qd = s V, lo <= qd <= hi, 0 <= s <= cap (the linear program)."""
    n = J.shape[1]
    c = np.r_[np.zeros(n), -1.0]
    A_eq = np.hstack([J, -V[:, None]])
    res = linprog(c, A_eq=A_eq, b_eq=np.zeros(6), bounds=[*zip(lo, hi), (0.0, cap)])
    return -res.fun if res.status == 0 else None


def test_the_scale_is_as_large_as_the_bounds_allow():
    # joints already moving along the twist at a random share of it (no multiple of V outside
    # reach), 10 ms ticks so that the bounds are wide
    arm = load_panda()
    solver = core.TwistToJoints(arm, dt=0.01, centering_gain=0.0)
    rng = np.random.default_rng(5)
    gaps = []
    for q in random_poses(arm, 150, 9):
        J = arm.tool_jacobian(q)
        V = rng.normal(size=6)
        V *= 10 ** rng.uniform(-2, 0.5) / np.linalg.norm(V)
        qd_prev = rng.uniform(0.0, 1.0) * np.linalg.pinv(J) @ V
        qd_prev = np.clip(qd_prev, -0.8 * arm.velocity, 0.8 * arm.velocity)
        out = solver.solve(J, q, qd_prev, np.zeros(7), V)
        if out.status & int(core.Status.LIMITS_INFEASIBLE | core.Status.TWIST_BENT):
            continue
        np.testing.assert_allclose(J @ out.qd, out.scale * V, atol=1e-9 * (1 + np.linalg.norm(V)))
        s = best_scale(J, V, solver.lower_bound, solver.upper_bound, out.scale_cap)
        assert s is not None
        assert out.scale <= s + 1e-7  # no solve beats the optimum: its bounds are the same
        gaps.append(s - out.scale)
    gaps = np.array(gaps)
    assert len(gaps) > 100
    # SNS saturates one joint at a time: the optimum in most cases, near it in the rest
    assert np.mean(gaps < 1e-6) > 0.95, np.sort(gaps)[-10:]
    assert gaps.max() < 0.05, np.sort(gaps)[-10:]


def test_bad_arm_inputs_are_refused():
    with pytest.raises(ValueError, match="ArmModel: acceleration: expected shape \\(7,\\)"):
        core.ArmModel(str(PANDA_URDF), "panda_link0", "panda_hand_tcp", np.ones(6), np.ones(7))
    with pytest.raises(ValueError, match="jerk .* must hold 7 finite values > 0"):
        core.ArmModel(str(PANDA_URDF), "panda_link0", "panda_hand_tcp", np.ones(7), -np.ones(7))
    with pytest.raises(ValueError, match="TwistToJoints: dt must be > 0"):
        core.TwistToJoints(load_panda(), dt=0.0)
    with pytest.raises(ValueError, match="TwistToJoints: position_margin must be >= 0 \\[rad\\]"):
        core.TwistToJoints(load_panda(), position_margin=-1e-3)
    solver = core.TwistToJoints(load_panda())
    with pytest.raises(ValueError, match="TwistToJoints.solve: J_T: expected shape \\(6, 7\\)"):
        solver.solve(np.zeros((6, 6)), panda_ready(), np.zeros(7), np.zeros(7), np.zeros(6))


def test_drakes_differential_ik_finds_the_same_largest_scale():
    """A second oracle: Drake's DoDifferentialInverseKinematics (PyPI drake 1.51.1) solves
    the same problem as a QP (J v = alpha V, 0 <= alpha <= 1, within velocity bounds, alpha
    weighted 100 against the null-space motion): given our solve's bounds of the tick, its
    alpha is the linear program's optimum, and our scale reaches it where the scale's ramp
    does not bind."""
    from pydrake.multibody.inverse_kinematics import (
        DifferentialInverseKinematicsParameters,
        DifferentialInverseKinematicsStatus,
        DoDifferentialInverseKinematics,
    )

    arm = load_panda()
    solver = core.TwistToJoints(arm, dt=0.01, centering_gain=0.0)
    rng = np.random.default_rng(11)
    compared = reached = 0
    for q in random_poses(arm, 80, 13):
        J = arm.tool_jacobian(q)
        V = rng.normal(size=6)
        V *= 10 ** rng.uniform(-1, 0.5) / np.linalg.norm(V)
        qd_prev = np.clip(0.5 * np.linalg.pinv(J) @ V, -0.8 * arm.velocity, 0.8 * arm.velocity)
        out = solver.solve(J, q, qd_prev, np.zeros(7), V)
        if out.status & int(core.Status.LIMITS_INFEASIBLE | core.Status.TWIST_BENT):
            continue
        lo, hi = solver.lower_bound, solver.upper_bound
        p = DifferentialInverseKinematicsParameters(7, 7)
        p.set_time_step(0.01)
        p.set_joint_velocity_limits((lo, hi))
        p.set_joint_centering_gain(np.zeros((7, 7)))
        res = DoDifferentialInverseKinematics(q, qd_prev, V, J, p)
        if res.status != DifferentialInverseKinematicsStatus.kSolutionFound:
            continue
        # Drake's QP is solved by OSQP to about 1e-3, and it gives up a little alpha for less
        # null-space motion (its -100 alpha against |P v|^2): its answers hold to TOL
        TOL = 2e-3
        v = res.joint_velocities
        assert (v >= lo - TOL * (1 + abs(lo))).all() and (v <= hi + TOL * (1 + abs(hi))).all()
        alpha = float(V @ (J @ v) / (V @ V))
        np.testing.assert_allclose(J @ v, alpha * V, atol=TOL * np.linalg.norm(V))
        optimum = best_scale(J, V, lo, hi, 1.0)
        assert alpha == pytest.approx(optimum, abs=TOL)
        assert out.scale <= optimum + 1e-7
        compared += 1
        reached += out.scale >= min(alpha, out.scale_cap) - TOL
    assert compared > 50
    assert reached >= 0.95 * compared
