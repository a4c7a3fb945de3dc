"""The haptic device: its model (URDF -> KDL), the wrench estimator and a virtual device."""

from __future__ import annotations

from pathlib import Path

from . import core

DEFAULT_URDF = Path(__file__).resolve().parent / "data" / "phantom_omni.urdf"

__all__ = ["DEFAULT_URDF", "load_model"]


def load_model(path: str | Path | None = None, base: str = "base", tip: str = "stylus"):
    """The device chain from `base` to `tip` of a URDF file (default: the PHANToM Omni).

    Returns a core.DeviceModel with fk(q), jacobian(q) (6 x n spatial, rotation first),
    mass_matrix(q), coriolis(q, qd) (the vector C(q, qd) qd) and gravity(q), all by KDL.
    """
    return core.DeviceModel(str(DEFAULT_URDF if path is None else path), base, tip)
