"""The haptic device: its model (URDF -> KDL), the wrench estimator and a virtual device."""

from __future__ import annotations

from pathlib import Path

from . import core

DEFAULT_URDF = Path(__file__).resolve().parent / "data" / "phantom_omni.urdf"

__all__ = ["DEFAULT_URDF", "load_model", "perturbed_urdf"]


def load_model(path: str | Path | None = None, base: str = "base", tip: str = "stylus"):
    """The device chain from `base` to `tip` of a URDF file (default: the PHANToM Omni).

    Returns a core.DeviceModel with fk(q), jacobian(q) (6 x n spatial, rotation first),
    mass_matrix(q), coriolis(q, qd) (the vector C(q, qd) qd) and gravity(q), all by KDL.
    """
    return core.DeviceModel(str(DEFAULT_URDF if path is None else path), base, tip)


def perturbed_urdf(
    out: Path, mass: float = 1.0, friction: float = 1.0, spread: float = 0.0, seed: int = 0
) -> Path:
    """The shipped Omni with its masses and inertias scaled by `mass` and its joint damping and
    friction by `friction`, written to `out`: a device that differs from the model. With
    `spread`, each link differs on its own besides (seeded): its mass and inertia by a factor
    in [1 - spread, 1 + spread], each coordinate of its centre of mass by up to `spread` of
    itself plus spread x 1 cm (so the gimbal's links, centred on their joints, move too)."""
    import random
    import xml.etree.ElementTree as ET

    rng = random.Random(seed)
    root = ET.parse(DEFAULT_URDF).getroot()
    for inertial in root.iter("inertial"):
        k = mass * (1.0 + spread * rng.uniform(-1.0, 1.0))
        m = inertial.find("mass")
        m.set("value", repr(float(m.get("value")) * k))
        inertia = inertial.find("inertia")
        for key, value in inertia.attrib.items():
            inertia.set(key, repr(float(value) * k))
        origin = inertial.find("origin")
        if origin is None:
            origin = ET.SubElement(inertial, "origin", xyz="0 0 0")
        xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()]
        xyz = [
            c * (1.0 + spread * rng.uniform(-1, 1)) + 0.01 * spread * rng.uniform(-1, 1)
            for c in xyz
        ]
        origin.set("xyz", " ".join(repr(c) for c in xyz))
    for dynamics in root.iter("dynamics"):
        for key, value in dynamics.attrib.items():
            dynamics.set(key, repr(float(value) * friction))
    Path(out).write_bytes(ET.tostring(root))
    return Path(out)
