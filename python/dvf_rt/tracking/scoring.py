"""A tracker run against the truth, event by event in simulated time, beside the two naive
baselines of the same frames (issue 25's scoring).

The error of a surface is taken where the tool works, the true sphere's top (c + r e_z):
the signed distance of that true point from the estimated sphere, ||p - c_est|| - r_est."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .heart_truth import HeartTruth
from .imaging import Modality, ecg_beats, frames
from .sphere_fit import fit_sphere
from .tracker import SIGMA_EVERY, HeartTracker, TrackerConfig


@dataclass
class TrackingRun:
    t: np.ndarray  # [s] output instants
    true: np.ndarray  # (n, 4) [m] the true sphere
    forecast: np.ndarray  # (n, 3, 4) the tracker's state: value, rate, acceleration
    held: np.ndarray  # (n, 4) the last frame's sphere
    linear: np.ndarray  # (n, 4) the last two frames' spheres extrapolated
    sigma: np.ndarray  # (n,) [m] the tracker's own 1-sigma
    flags: np.ndarray  # (n,) tracker.py's flags
    refused: int  # frames the gate refused
    outliers: int  # frames displaced on purpose
    extras: dict = field(default_factory=dict)

    def error(self, which: str) -> np.ndarray:
        """[m] the surface's error of 'forecast', 'held' or 'linear' at every instant."""
        est = {"forecast": self.forecast[:, 0], "held": self.held, "linear": self.linear}[which]
        top = self.true[:, :3] + self.true[:, 3:4] * np.array([0.0, 0.0, 1.0])
        return np.linalg.norm(top - est[:, :3], axis=1) - est[:, 3]

    def rms(self, which: str, settle: float) -> float:
        e = self.error(which)[self.t >= settle]
        return float(np.sqrt(np.mean(e * e)))

    def jerk(self, settle: float) -> float:
        """[m/s^3] the largest jerk of the published top (cz + r), by differences of its
        acceleration from one output to the next."""
        a = self.forecast[:, 2, 2] + self.forecast[:, 2, 3]
        keep = self.t[1:] >= settle
        return float(np.max(np.abs(np.diff(a) / np.diff(self.t))[keep]))


def misregistration(translation: float, rotation: float, seed: int = 0) -> np.ndarray:
    """A 4x4 error transform: `translation` [m] and `rotation` [rad] about random axes."""
    rng = np.random.default_rng(seed)
    axis, shift = rng.standard_normal(3), rng.standard_normal(3)
    axis, shift = axis / np.linalg.norm(axis), shift / np.linalg.norm(shift)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    E = np.eye(4)
    E[:3, :3] = np.eye(3) + np.sin(rotation) * K + (1 - np.cos(rotation)) * K @ K
    E[:3, 3] = translation * shift
    return E


def run_tracking(
    truth: HeartTruth,
    mod: Modality,
    config: TrackerConfig | None = None,
    seed: int = 0,
    X_WI_error: np.ndarray | None = None,
    rate: float | None = None,
    outlier_bursts=(),
    drops=(),
    ecg_drops=(),
    stamp_error: float = 0.0,
    timings: dict | None = None,
) -> TrackingRun:
    """The tracker fed by `mod`'s frames and the ECG of `truth`, its output sampled at `rate`
    [Hz] (default the daemon's haptic rate, as dvf-rt track publishes) from 0 to the truth's
    duration. The imaging frame is the world's (X_IW = I); the tracker maps points by
    X_WI_error (default I: perfect registration). ecg_drops: (start, length) spans without
    R-waves; stamp_error [s]: each frame's acquisition is stamped this late, and the tracker is
    not told. timings, if given, gets the work of each output tick
    (the state, its confidence and every SIGMA_EVERY-th its sigma, as dvf-rt track does) and of
    each frame (the sphere fit and the filter's update) and of each R-wave [ns] in lists
    "tick", "frame" and "r_wave"."""
    from .. import core

    rate = rate or core.RtCycle.DEFAULTS["haptic_rate"]
    timings = {} if timings is None else timings
    timings.setdefault("tick", [])
    timings.setdefault("frame", [])
    timings.setdefault("r_wave", [])
    tracker = HeartTracker(config)
    X_WI = np.eye(4) if X_WI_error is None else X_WI_error
    seen = frames(truth, mod, np.eye(4), seed=seed, outlier_bursts=outlier_bursts, drops=drops)
    r_waves, r_known = ecg_beats(truth, mod)
    keep = [not any(s <= t < s + n for s, n in ecg_drops) for t in r_waves]
    r_waves, r_known = r_waves[keep], r_known[keep]
    events = [(f.t_available, 1, f) for f in seen] + [(k, 0, r) for r, k in zip(r_waves, r_known)]
    events.sort(key=lambda e: (e[0], e[1]))
    ticks = np.arange(0.0, truth.duration, 1.0 / rate)
    n = len(ticks)
    forecast = np.full((n, 3, 4), np.nan)
    held, linear = np.full((n, 4), np.nan), np.full((n, 4), np.nan)
    sigma, flags = np.full(n, np.nan), np.zeros(n, int)
    fits: list[tuple[float, np.ndarray]] = []
    e = 0
    for i, t in enumerate(ticks):
        while e < len(events) and events[e][0] <= t:
            t_event, kind, item = events[e]
            if kind == 0:
                t0 = time.perf_counter_ns()
                tracker.on_r_wave(float(item), t_event)
                timings["r_wave"].append(time.perf_counter_ns() - t0)
            else:
                t0 = time.perf_counter_ns()
                p_W = item.points_I @ X_WI[:3, :3].T + X_WI[:3, 3]
                z, R = fit_sphere(p_W, item.sigma)
                tracker.on_frame(item.t_acquired + stamp_error, z, R, t_event)
                timings["frame"].append(time.perf_counter_ns() - t0)
                fits.append((item.t_acquired, z))
            e += 1
        t0 = time.perf_counter_ns()
        if tracker.ready():
            forecast[i] = tracker.state(t)
            sigma[i] = tracker.sigma(t) if i % SIGMA_EVERY == 0 else sigma[i - 1]
        flags[i] = tracker.flags(t)
        if tracker.ready():
            timings["tick"].append(time.perf_counter_ns() - t0)
        if fits:
            held[i] = fits[-1][1]
        if len(fits) >= 2:
            (t0, z0), (t1, z1) = fits[-2], fits[-1]
            linear[i] = z1 + (z1 - z0) * (t - t1) / (t1 - t0)
    return TrackingRun(
        ticks,
        truth.params(ticks),
        forecast,
        held,
        linear,
        sigma,
        flags,
        tracker.refused,
        sum(f.outlier for f in seen),
    )
