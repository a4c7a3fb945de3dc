"""The haptic device in plain numpy: the URDF read with xml.etree, forward kinematics, the
spatial Jacobian and Newton-Euler dynamics (M qdd + C qd + G = tau) in world axes."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from .se3 import cross, so3_exp


def _floats(text, n=3):
    return np.array([float(x) for x in (text or " ".join(["0"] * n)).split()])


def _rpy(r):
    cr, sr, cp, sp, cy, sy = (
        np.cos(r[0]),
        np.sin(r[0]),
        np.cos(r[1]),
        np.sin(r[1]),
        np.cos(r[2]),
        np.sin(r[2]),
    )
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx  # URDF rpy: fixed axes x, y, z


def _origin(elem):
    o = elem.find("origin")
    T = np.eye(4)
    if o is not None:
        T[:3, :3] = _rpy(_floats(o.get("rpy")))
        T[:3, 3] = _floats(o.get("xyz"))
    return T


@dataclass
class Link:
    origin: np.ndarray  # 4x4 joint origin in the parent link
    axis: np.ndarray  # joint axis in the joint frame
    mass: float
    com: np.ndarray  # centre of mass in the link frame
    inertia: np.ndarray  # about the centre of mass, link axes
    damping: float  # [N m s/rad]
    friction: float  # [N m] Coulomb


def chain(path, tip: str = "stylus") -> list[Link]:
    """The revolute chain from the root to `tip`, root first."""
    root = ET.parse(path).getroot()
    links = {lk.get("name"): lk for lk in root.findall("link")}
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    out, name = [], tip
    while name in joints:
        j = joints[name]
        inertial = links[name].find("inertial")
        T_in = _origin(inertial)
        i = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
        I = np.array(
            [
                [i["ixx"], i["ixy"], i["ixz"]],
                [i["ixy"], i["iyy"], i["iyz"]],
                [i["ixz"], i["iyz"], i["izz"]],
            ]
        )
        R_in = T_in[:3, :3]
        dyn = j.find("dynamics")
        out.append(
            Link(
                _origin(j),
                _floats(j.find("axis").get("xyz")),
                float(inertial.find("mass").get("value")),
                T_in[:3, 3],
                R_in @ I @ R_in.T,
                float(dyn.get("damping", 0.0)) if dyn is not None else 0.0,
                float(dyn.get("friction", 0.0)) if dyn is not None else 0.0,
            )
        )
        name = j.find("parent").get("link")
    return out[::-1]


def fk_frames(links: list[Link], q) -> list[np.ndarray]:
    """The pose of every joint frame after its rotation, root first (the last: the tip). A
    complex q gives complex frames (complex-step derivatives)."""
    dtype = np.result_type(np.asarray(q), float)
    T, frames = np.eye(4, dtype=dtype), []
    for lk, qi in zip(links, q):
        R = np.eye(4, dtype=dtype)
        R[:3, :3] = so3_exp(qi * lk.axis)
        T = T @ lk.origin @ R
        frames.append(T)
    return frames


def spatial_jacobian(links: list[Link], q, frames=None) -> tuple[np.ndarray, np.ndarray]:
    """(J, g): V^s = J qd (rotation first), column i = (z_i, p_i x z_i); g the tip pose.
    frames: fk_frames(links, q), if already computed."""
    frames = fk_frames(links, q) if frames is None else frames
    J = np.empty((6, len(links)))
    for i, (lk, T) in enumerate(zip(links, frames)):
        z = T[:3, :3] @ lk.axis
        J[:3, i] = z
        J[3:, i] = cross(T[:3, 3], z)
    return J, frames[-1]


def kinetic_energy(links: list[Link], q, qd) -> complex:
    """T = sum over the links of (m |v_c|^2 + w . I w) / 2, from the frames and the joint screws
    (no mass matrix); q and qd may be complex. dT/dqd = M qd and dT/dq = C(q, qd)^T qd."""
    frames = fk_frames(links, q)
    w = v0 = 0.0  # the spatial twist: angular velocity, velocity of the point at the origin
    T = 0.0
    for lk, F, qdi in zip(links, frames, qd):
        z = F[:3, :3] @ lk.axis
        w = w + z * qdi
        v0 = v0 + cross(F[:3, 3], z) * qdi
        c = F[:3, :3] @ lk.com + F[:3, 3]
        v_c = v0 + cross(w, c)
        Iw = F[:3, :3] @ lk.inertia @ F[:3, :3].T
        T = T + 0.5 * (lk.mass * (v_c @ v_c) + w @ Iw @ w)
    return T


def rne(links: list[Link], q, qd, qdd, g, frames=None) -> np.ndarray:
    """Joint torques of M qdd + C qd + G (gravity g in base axes) by Newton-Euler.
    frames: fk_frames(links, q), if already computed."""
    frames = fk_frames(links, q) if frames is None else frames
    w, al, a, p_prev = np.zeros(3), np.zeros(3), -np.asarray(g, float), np.zeros(3)
    kin = []
    for lk, T, qdi, qddi in zip(links, frames, qd, qdd):
        p, R = T[:3, 3], T[:3, :3]
        z = R @ lk.axis
        a = a + cross(al, p - p_prev) + cross(w, cross(w, p - p_prev))
        al = al + z * qddi + cross(w, z * qdi)
        w = w + z * qdi
        r = R @ lk.com
        a_c = a + cross(al, r) + cross(w, cross(w, r))
        kin.append((p, z, r, w, al, a_c, lk.mass, R @ lk.inertia @ R.T))
        p_prev = p
    tau, f, n, p_next = np.zeros(len(q)), np.zeros(3), np.zeros(3), None
    for i in reversed(range(len(q))):
        p, z, r, w, al, a_c, m, Iw = kin[i]
        f_i = m * a_c + f
        n = (
            n
            + (cross(p_next - p, f) if p_next is not None else 0.0)
            + cross(r, m * a_c)
            + Iw @ al
            + cross(w, Iw @ w)
        )
        f, p_next = f_i, p
        tau[i] = z @ n
    return tau


def friction_torque(links: list[Link], qd) -> np.ndarray:
    """b qd + f_c tanh(qd / 0.01 rad/s), the model's joint friction."""
    b = np.array([lk.damping for lk in links])
    fc = np.array([lk.friction for lk in links])
    return b * qd + fc * np.tanh(np.asarray(qd) / 0.01)
