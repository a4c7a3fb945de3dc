"""Simulated imaging of the true heart: frames of surface points at a modality's rate, latency
and noise, with dropped frames and outliers, and the ECG's R-waves (issue 25).

A frame is acquired at t_acquired and available at t_acquired + latency; its points are
expressed in the imaging frame I, p_I = X_IW p_W, each with isotropic noise of sigma [m] per
axis. An outlier frame is displaced as a whole by `outlier_size` in a random direction (a
tracking jump). The R-wave of each beat is available `ecg_latency` after it."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class Modality:
    name: str
    rate: float  # [Hz] frames per second
    latency: float  # [s] acquisition to availability (acquisition and processing)
    sigma: float  # [m] noise of one point, per axis
    points: int  # [-] surface points per frame
    cap: float  # [rad] half-angle of the visible cap about the imaging direction
    drop_rate: float = 0.02  # [-] chance that a frame is lost
    outlier_rate: float = 0.01  # [-] chance that a frame is displaced
    outlier_size: float = 0.005  # [m] its displacement
    ecg_latency: float = 0.001  # [s] R-wave to its message


# Issue 25's anchors: 3D ultrasound about 20-30 volumes/s with 50-150 ms and 0.2-0.5 mm; a
# stereo endoscope 30-100 Hz with 20-50 ms. The imaging direction is the world's +z.
MODALITIES = {
    "ultrasound": Modality(
        "ultrasound", rate=28.0, latency=0.070, sigma=0.0003, points=40, cap=np.radians(60)
    ),
    "endoscope": Modality(
        "endoscope", rate=60.0, latency=0.030, sigma=0.0001, points=40, cap=np.radians(45)
    ),
}


def modality(name: str, **overrides) -> Modality:
    """The modality `name` of MODALITIES with fields replaced (ValueError for an unknown name
    or field)."""
    if name not in MODALITIES:
        raise ValueError(f"modality '{name}': expected one of {', '.join(MODALITIES)}")
    try:
        return replace(MODALITIES[name], **overrides)
    except TypeError as e:
        raise ValueError(f"modality '{name}': {e}") from None


@dataclass
class Frame:
    seq: int
    t_acquired: float  # [s]
    t_available: float  # [s]
    points_I: np.ndarray  # (n, 3) [m] in the imaging frame
    sigma: float  # [m] per point and axis
    outlier: bool  # displaced on purpose (the truth's label, not on the wire)


def frames(
    truth,
    mod: Modality,
    X_IW: np.ndarray,
    seed: int = 0,
    t_end: float | None = None,
    outlier_bursts=(),
    drops=(),
):
    """The frames of `truth` seen by `mod` from t = 0 to t_end (default the truth's duration):
    a list of Frame, lost ones left out. outlier_bursts and drops: (start, length) [s] spans in
    which every frame is displaced, or lost."""
    rng = np.random.default_rng(seed)
    t_end = truth.duration if t_end is None else t_end
    out = []
    acquired = np.arange(0.0, t_end, 1.0 / mod.rate)
    spheres = truth.params(acquired)  # at once: each lookup reads the whole grid
    for seq, t_a in enumerate(acquired):
        # Every draw is made for every frame, so a frame's noise does not depend on the rates.
        lost = rng.uniform() < mod.drop_rate
        displaced = rng.uniform() < mod.outlier_rate
        jump = rng.standard_normal(3)
        directions = _cap_directions(rng, mod.points, mod.cap)
        noise = mod.sigma * rng.standard_normal((mod.points, 3))
        if lost or any(s <= t_a < s + n for s, n in drops):
            continue
        displaced |= any(s <= t_a < s + n for s, n in outlier_bursts)
        c_r = spheres[seq]
        p_W = c_r[:3] + c_r[3] * directions + noise
        if displaced:
            p_W = p_W + mod.outlier_size * jump / np.linalg.norm(jump)
        p_I = p_W @ X_IW[:3, :3].T + X_IW[:3, 3]
        out.append(Frame(seq, float(t_a), float(t_a + mod.latency), p_I, mod.sigma, displaced))
    return out


def ecg_beats(truth, mod: Modality) -> tuple[np.ndarray, np.ndarray]:
    """(R-wave times [s], their availability [s]) of the truth's beats."""
    return truth.r_waves, truth.r_waves + mod.ecg_latency


def _cap_directions(rng, n: int, cap: float) -> np.ndarray:
    """n unit vectors uniform on the cap of half-angle `cap` about +z."""
    z = rng.uniform(np.cos(cap), 1.0, n)
    phi = rng.uniform(0.0, 2 * np.pi, n)
    s = np.sqrt(1 - z * z)
    return np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=1)
