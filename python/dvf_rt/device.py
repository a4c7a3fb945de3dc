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


def perturbed_urdf(out: Path, mass: float = 1.0, friction: float = 1.0) -> Path:
    """The shipped Omni with its masses and inertias scaled by `mass` and its joint damping and
    friction by `friction`, written to `out`: a device that differs from the model."""
    import re

    def scale(text, factor):
        return re.sub(r'="([-0-9.e]+)"', lambda k: f'="{float(k.group(1)) * factor!r}"', text)

    text = DEFAULT_URDF.read_text()
    text = re.sub(r'<mass value="[^"]+"', lambda m: scale(m.group(0), mass), text)
    text = re.sub(r"<inertia [^>]*", lambda m: scale(m.group(0), mass), text)
    text = re.sub(r"<dynamics [^>]*", lambda m: scale(m.group(0), friction), text)
    Path(out).write_text(text)
    return Path(out)
