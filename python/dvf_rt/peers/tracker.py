"""The heart tracker as an LCM peer: imaging frames and R-waves in, the environment out.

Contract (docs/environment.md): observation_t frames (DVF_OBSERVATION) are mapped to the world
by the registration X_WI, their acquisition stamps corrected by the calibrated latency offset,
fitted with a sphere and given to the tracker; ecg_t R-waves (DVF_ECG) set its phase. Every
millisecond it publishes environment_t on DVF_ENVIRONMENT: the sphere forecast at that instant
with its rates and accelerations, its sigma and its confidence bits, once it has a forecast."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from ..tracking.sphere_fit import fit_sphere
from ..tracking.tracker import SIGMA_EVERY, HeartTracker, TrackerConfig


@dataclass
class Registration:
    """The imaging frame in the world and the pipeline's stamp error (calibration.py)."""

    X_WI: np.ndarray = field(default_factory=lambda: np.eye(4))
    stamp_offset: float = 0.0  # [s] how late the pipeline stamps its acquisitions

    @staticmethod
    def read(path: str) -> Registration:
        """From a JSON file {"X_WI": 4x4 rows, "stamp_offset": s}; ValueError saying what is
        wrong where."""
        try:
            data = json.loads(open(path).read())
        except (OSError, json.JSONDecodeError) as e:
            raise ValueError(f"registration {path}: {e}") from None
        X = np.asarray(data.get("X_WI", np.eye(4)), float)
        if X.shape != (4, 4) or not np.allclose(X[3], (0, 0, 0, 1)):
            raise ValueError(f"registration {path}: X_WI must be a 4x4 rigid transform")
        R = X[:3, :3]
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) <= 0:
            raise ValueError(f"registration {path}: X_WI's rotation is not a rotation")
        return Registration(X, float(data.get("stamp_offset", 0.0)))


class TrackerPeer:
    """The tracker behind the subscriptions; times in seconds from `wall0` [us]."""

    def __init__(
        self, lc, channels: dict, config: TrackerConfig, registration: Registration, wall0: int
    ):
        from ..lcmtypes import ecg_t, observation_t

        self.tracker = HeartTracker(config)
        self.registration = registration
        self.wall0 = wall0
        self.refused = 0  # messages that did not decode or held too few points
        self.frames = self.r_waves = 0
        self.now = 0.0
        self._sigma, self._ticks = 0.0, 0

        def on_frame(_channel, data):
            try:
                m = observation_t.decode(data)
                p_I = np.c_[m.x, m.y, m.z]
                z, R = fit_sphere(self._to_world(p_I), m.sigma)
            except (ValueError, OSError, np.linalg.LinAlgError):
                self.refused += 1
                return
            t_a = 1e-6 * (m.utime_acquired - self.wall0) - self.registration.stamp_offset
            self.frames += self.tracker.on_frame(t_a, z, R, self.now)

        def on_r_wave(_channel, data):
            try:
                m = ecg_t.decode(data)
            except (ValueError, OSError):
                self.refused += 1
                return
            self.tracker.on_r_wave(1e-6 * (m.utime_r_wave - self.wall0), self.now)
            self.r_waves += 1

        lc.subscribe(channels["observation"], on_frame)
        lc.subscribe(channels["ecg"], on_r_wave)

    def _to_world(self, p_I: np.ndarray) -> np.ndarray:
        X = self.registration.X_WI
        return p_I @ X[:3, :3].T + X[:3, 3]

    def message(self, seq: int, utime: int):
        """environment_t of the forecast at now, or None before there is one."""
        from .environment import environment_message

        if not self.tracker.ready():
            return None
        s = self.tracker.state(self.now)
        state = {
            "kind": "sphere",
            "t_env": self.now,
            "params": s[0],
            "dparams": s[1],
            "ddparams": s[2],
        }
        m = environment_message(state, seq, utime)
        if self._ticks % SIGMA_EVERY == 0:
            self._sigma = self.tracker.sigma(self.now)
        self._ticks += 1
        m.sigma = self._sigma
        m.confidence = self.tracker.flags(self.now)
        return m


def run_tracker(
    lc,
    channels: dict,
    config: TrackerConfig,
    registration: Registration,
    duration: float,
    stop,
    rate: float,
    on_trusted=None,
) -> dict:
    """Track and publish at `rate` [Hz] until `duration` [s] (0: until stop()); on_trusted()
    once, at the first state without a bit dvf-rtd distrusts by default (the forecast warm)."""
    from .. import core
    from .clock import Periodic, wall_utime

    distrusted = sum(bit for bit, _, default in core.CONFIDENCE.values() if default)
    wall0 = wall_utime()
    peer = TrackerPeer(lc, channels, config, registration, wall0)
    clock = Periodic(rate)
    seq = sent = 0
    while not stop() and (duration <= 0 or clock.elapsed() < duration):
        utime = wall_utime()
        peer.now = 1e-6 * (utime - wall0)
        try:
            while lc.handle_timeout(0) > 0:
                pass
        except OSError:  # a signal interrupted the wait (up's stop): the next tick takes the rest
            pass
        m = peer.message(seq, utime)
        if m is not None:
            lc.publish(channels["environment"], m.encode())
            sent += 1
            if on_trusted is not None and not m.confidence & distrusted:
                on_trusted()
                on_trusted = None
        seq += 1
        clock.wait()
    return {
        "sent": sent,
        "frames": peer.frames,
        "r_waves": peer.r_waves,
        "refused": peer.refused,
        "gated": peer.tracker.refused,
    }
