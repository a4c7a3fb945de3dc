"""The heart tracker: a Kalman filter on a Fourier-series model of the surface, forecast through
the imaging latency and published as a smooth state (issue 25).

Each of the sphere's parameters (cx, cy, cz, r) is modelled as a local trend (level and slope,
driven by white acceleration: respiration) plus K cardiac harmonics in the phase theta,

    y_j(t) = m_j + m_j' (t - t_k) + sum_k a_jk cos(2 pi k theta) + b_jk sin(2 pi k theta),

the coefficients random walks (Yuen et al., IJRR 2009, with the trend for respiration). With
the ECG the phase comes from the R-waves (cardiac_phase.py), and the beat in progress has two
states of its own, set at each R-wave and then estimated from the images: its interval (from
the last one; respiration moves it by tens of ms from one beat to the next) and its gain on the
harmonics (from 1; widely for a premature beat, whose shape is also kept from spoiling the
normal beat's). Without the ECG the phase and the heart rate are those two states instead.
Both are extended Kalman filters. A frame
enters at its acquisition time as the sphere fitted to its points, with that fit's covariance
plus a floor for what the model leaves out; a frame whose innovation is beyond the gate is
refused.

The forecast is the model at the present instant. Every change of the model (a frame, an
R-wave) would step it; the step is instead blended out by a quintic Hermite in value, rate and
acceleration, so the published state is continuous to its acceleration. The blend lasts the
shortest time in [blend_min, blend] that keeps its jerk within `jerk_limit`: a small
correction (most of them) is done with quickly, a large one spread out (the experiment's
trade table measures it against the fixed 80 ms blend-out it replaced)."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from .. import core
from .cardiac_phase import CardiacPhase

CHANNELS = 4  # cx, cy, cz, r

SIGMA_EVERY = 10  # [-] output ticks per update of the published sigma (a 42-state prediction)

# Why the forecast is weak: environment_t's confidence bits (common/confidence.hpp).
WARMING_UP = core.CONFIDENCE["warming_up"][0]  # not yet enough frames and beats
FRAMES_LOST = core.CONFIDENCE["frames_lost"][0]  # no frame for longer than `frames_lost`
OUTLIERS = core.CONFIDENCE["outliers"][0]  # the last `outlier_burst` frames were all refused
ECTOPIC = core.CONFIDENCE["ectopic"][0]  # the beat in progress came premature
NO_ECG = core.CONFIDENCE["no_ecg"][0]  # no R-wave for `ecg_lost` seconds


# [m/s^3] the jerk limit dvf-rt up gives the tracker with an arm: about the true heart's own
# largest; an arm follows a surface no rougher than the heart better than a sharper forecast
# (the experiment's Panda rows, docs/experiments/tracking.md).
ARM_JERK_LIMIT = 30.0


@dataclass
class TrackerConfig:
    harmonics: int = 8  # [-] K
    use_ecg: bool = True
    heart_rate: float = 1.2  # [Hz] prior (and nominal, until beats are seen)
    systole: float = 0.30  # [s] the tracker's systole (cardiac_phase.py)
    q_trend: float = 0.01**2  # [m^2/s^3] white acceleration of the trend
    q_coefficient: float = 0.00003**2  # [m^2/s] random walk of a harmonic's coefficient
    interval_sigma: float = 0.15  # [s] (ECG) prior of a beat's interval about the last one
    gain_sigma: float = 0.05  # [-] (ECG) prior of a beat's gain about 1
    ectopic_gain_sigma: float = 0.4  # [-] (ECG) that of a premature beat
    q_phase: float = 0.02**2  # [beats^2/s] (no ECG) random walk of the phase
    q_rate: float = 0.05**2  # [Hz^2/s] (no ECG) random walk of the heart rate
    model_floor: float = 0.00005  # [m] what the model leaves out, added to each fit's noise
    gate: float = 25.0  # [-] refuse a frame whose innovation's squared Mahalanobis exceeds it
    narrowed_gate: float = 0.5  # [-] the gate's share while frames are being refused
    relock_window: float = 1.5  # [s] (no ECG) of frames a relock fits its phase to
    gate_after: int = 10  # [-] frames taken since the start or a relock before the gate acts
    reinit_after: int = 8  # [-] refused frames in a row after which the filter starts over
    jerk_limit: float = 1000.0  # [m/s^3] of a blend, per parameter (libfranka's Cartesian: 6500)
    blend_min: float = 0.01  # [s] a correction's shortest blend-out
    blend: float = 0.2  # [s] its longest (the jerk may then exceed jerk_limit)
    frames_lost: float = 0.15  # [s] without a frame: FRAMES_LOST
    outlier_burst: int = 3  # [-] refused frames in a row: OUTLIERS
    ecg_lost: float = 2.5  # [s] without an R-wave: NO_ECG (the phase waits at the beat's end)
    warm_up: float = 4.0  # [s] of frames, from the first (or a relock), before it is trusted


class HeartTracker:
    def __init__(self, config: TrackerConfig | None = None):
        self.config = c = config or TrackerConfig()
        if c.harmonics < 1:
            raise ValueError(f"TrackerConfig.harmonics {c.harmonics}: expected >= 1")
        if not (c.jerk_limit > 0 and 0 < c.blend_min <= c.blend):
            raise ValueError(
                f"TrackerConfig: jerk_limit {c.jerk_limit} m/s^3, blend_min {c.blend_min} s, "
                f"blend {c.blend} s: expected a positive limit and 0 < blend_min <= blend"
            )
        self.phase = CardiacPhase(c.heart_rate, c.systole)
        self.per = 2 + 2 * c.harmonics  # states per channel
        # After the channels: with the ECG the open beat's interval [s] and gain [-]; without
        # it the phase [beats] and the heart rate [Hz].
        self.n = CHANNELS * self.per + 2
        self._i0 = CHANNELS * self.per
        self._harmonic_index = np.concatenate(
            [np.arange(j * self.per + 2, (j + 1) * self.per) for j in range(CHANNELS)]
        )
        self._levels = np.arange(CHANNELS) * self.per  # each channel's level; its slope is next
        self._kk = 2 * np.pi * np.arange(1, c.harmonics + 1)  # [rad/beat] of each harmonic
        # The prediction's process noise over a span d [s] is the sum over k of
        # _Q[k] d^(k+1) / (k+1): the trend's white acceleration (k = 0, 1, 2), the harmonics'
        # random walks and, without the ECG, the phase's and the rate's (k = 0).
        self._Q = np.zeros((3, self.n, self.n))
        for o in self._levels:
            self._Q[0, o + 1, o + 1] = c.q_trend
            self._Q[1, o, o + 1] = self._Q[1, o + 1, o] = c.q_trend
            self._Q[2, o, o] = c.q_trend
        self._Q[0, self._harmonic_index, self._harmonic_index] = c.q_coefficient
        if not c.use_ecg:
            self._Q[0, self._i0, self._i0] = c.q_phase
            self._Q[0, self._i0 + 1, self._i0 + 1] = c.q_rate
        self.t_k = None  # [s] acquisition time of the last frame taken
        self.t_last_frame = None  # [s] its arrival
        self.t_last_r = None  # [s] arrival of the last R-wave
        self.refused_in_a_row = 0
        self.refused = 0
        self.ectopic_until = -math.inf
        self._closed_gain = 1.0  # the gain of the beat before the open one
        self._normal_shape = None  # (x, P) of the harmonics before an ectopic beat
        self._recent = deque()  # (t_acquired, z) of the frames seen in the last relock_window
        self._blend_at = None  # [s] start of the blend in effect
        self._blend = np.zeros((3, CHANNELS))  # its value, rate and acceleration then
        self._blend_for = c.blend  # [s] its length
        self._reset_filter()

    def warm(self) -> bool:
        """Whether frames have come for `warm_up` seconds since the start or the last relock."""
        return self.t_start is not None and self.t_k - self.t_start >= self.config.warm_up

    def _relock(self):
        """The filter started again, the harmonics and their covariance kept (and, without the
        ECG, the heart rate) once they were learnt; before, all of it starts over (what a
        displaced first frame put into them would be kept with them: seen as 13 mm
        coefficients and a run never trusted)."""
        if not self.shape_known:
            self._reset_filter()
            return
        h = self._harmonic_index
        x, P, known = self.x[h].copy(), self.P[np.ix_(h, h)].copy(), self.shape_known
        rate = self.x[self._i0 + 1]
        self._reset_filter()
        self.x[h], self.P[np.ix_(h, h)], self.shape_known = x, P, known
        if not self.config.use_ecg:
            self.x[self._i0 + 1] = rate

    def _phase_of_recent(self, x: np.ndarray, t: float) -> float:
        """(No ECG) the phase at t [beats] that best fits the learnt shape, at the state's heart
        rate, to the frames of the last relock_window (each channel's level taken out):
        a search over a grid of 200 phases, since the phase is lost when a relock is needed and
        its likelihood has as many peaks as harmonics."""
        times = np.array([s for s, _ in self._recent])
        fits = np.array([f for _, f in self._recent])
        fits -= fits.mean(0)
        k = np.arange(1, self.config.harmonics + 1)
        rate = x[self._i0 + 1]
        best, best_cost = 0.0, np.inf
        for theta in np.arange(200) / 200:
            arg = 2 * np.pi * np.outer(theta + rate * (times - t), k)
            shape = np.stack(
                [
                    np.cos(arg) @ x[j * self.per + 2 : (j + 1) * self.per : 2]
                    + np.sin(arg) @ x[j * self.per + 3 : (j + 1) * self.per : 2]
                    for j in range(CHANNELS)
                ],
                axis=1,
            )
            cost = float(np.sum((fits - (shape - shape.mean(0))) ** 2))
            if cost < best_cost:
                best, best_cost = theta, cost
        return best

    def _reset_filter(self):
        c = self.config
        self.x = np.zeros(self.n)
        P = np.zeros(self.n)
        for j in range(CHANNELS):
            o = j * self.per
            P[o : o + 2] = (0.05**2, 0.05**2)
            P[o + 2 : o + self.per] = 0.005**2
        i = self._i0
        if c.use_ecg:
            self.x[i : i + 2] = (self.phase.predicted_interval(), 1.0)
            P[i : i + 2] = (c.interval_sigma**2, c.gain_sigma**2)
        else:
            self.x[i : i + 2] = (0.0, c.heart_rate)
            P[i : i + 2] = (0.3**2, (0.2 * c.heart_rate) ** 2)
        self.P = np.diag(P)
        self.t_start = None  # [s] acquisition of the first frame since the start (or a relock)
        self.taken = 0  # frames taken since then
        self.shape_known = False  # the harmonics were learnt (a whole warm-up went by)

    # --- events --------------------------------------------------------------------------
    def on_r_wave(self, t_r: float, now: float) -> None:
        """An R-wave at t_r [s], known at now [s] (ignored without the ECG or unless after
        the last one)."""
        c = self.config
        if not c.use_ecg or (self.phase.beats and t_r <= self.phase.beats[-1]):
            return
        before = self._output(now) if self.ready() else None
        closes_ectopic = bool(self.phase.premature) and self.phase.premature[-1]
        premature = self.phase.add_r_wave(t_r)
        self.t_last_r = now
        # A new beat: its interval starts from the last one (a premature one's from the full
        # compensatory pause: it and the one before fill two), its gain from 1; both are
        # uncorrelated with the rest.
        rr = self.phase.predicted_interval()
        i = self._i0
        self._closed_gain = self.x[i + 1]
        self.x[i] = 2 * rr - (self.phase.beats[-1] - self.phase.beats[-2]) if premature else rr
        self.x[i + 1] = 1.0
        self.P[i : i + 2, :] = self.P[:, i : i + 2] = 0.0
        self.P[i, i] = c.interval_sigma**2
        self.P[i + 1, i + 1] = (c.ectopic_gain_sigma if premature else c.gain_sigma) ** 2
        if premature:
            # The normal beat's shape is kept aside while the images follow the ectopic one.
            self._normal_shape = (self.x.copy(), self.P.copy())
            self.ectopic_until = t_r + 2 * rr
        elif closes_ectopic and self._normal_shape is not None:
            x, P = self._normal_shape
            h = self._harmonic_index
            self.x[h] = x[h]
            self.P[h, :] = 0.0
            self.P[:, h] = 0.0
            self.P[np.ix_(h, h)] = P[np.ix_(h, h)]
            self._normal_shape = None
        if before is not None:
            self._start_blend(now, before)

    def on_frame(self, t_acquired: float, z: np.ndarray, R: np.ndarray, now: float) -> bool:
        """A frame acquired at t_acquired [s], known at now: z the fitted sphere in the world
        [m], R its covariance [m^2]. Returns whether it was taken (False: refused by the gate,
        older than the last one, before the phase can be known, or from an ectopic beat that
        has ended)."""
        c = self.config
        if self.t_k is not None and t_acquired <= self.t_k:
            return False
        if c.use_ecg and not (self.phase.beats and t_acquired >= self.phase.beats[0]):
            return False
        self.t_last_frame = now
        if (
            c.use_ecg
            and self.phase.premature_at(t_acquired)
            and not self.phase.in_open_beat(t_acquired)
        ):
            return False
        before = self._output(now) if self.ready() else None
        R = R + c.model_floor**2 * np.eye(CHANNELS)
        self._recent.append((t_acquired, z))  # refused or not: a relock fits its phase to them
        while self._recent[0][0] < t_acquired - c.relock_window:
            self._recent.popleft()
        x, P = self._predict(t_acquired)
        if self.t_k is None:
            x[self._levels] = z  # the first frame sets the levels
        H, h = self._measurement(x, t_acquired)
        nu = z - h
        S = H @ P @ H.T + R
        # After a refusal the gate narrows: the filter's uncertainty grows while it refuses, and
        # the tail of a burst would pass the first gate (seen in the outlier-burst test).
        gate = c.gate if self.refused_in_a_row == 0 else c.gate * c.narrowed_gate
        if self.taken >= c.gate_after and nu @ np.linalg.solve(S, nu) > gate:
            self.refused += 1
            self.refused_in_a_row += 1
            if self.refused_in_a_row < c.reinit_after:
                return False
            # Refused for too long: the surface has moved for good (or the phase is lost);
            # lock again from here, keeping the shape learnt.
            self._relock()
            x, P = self.x.copy(), self.P.copy()
            x[self._levels] = z
            if not c.use_ecg and self.shape_known:
                x[self._i0] = self._phase_of_recent(x, t_acquired)
                P[self._i0, self._i0] = 0.02**2
            H, h = self._measurement(x, t_acquired)
            nu = z - h
            S = H @ P @ H.T + R
        self.refused_in_a_row = 0
        K = np.linalg.solve(S, H @ P).T
        if not self.shape_known:
            # The beat's own states (its interval and gain; without the ECG the phase and the
            # rate) stay at their priors until the shape is learnt: with no shape yet they are
            # unobservable, and traded against the harmonics they made the filter diverge
            # (seen on the endoscope's 60 Hz frames: coefficients of 17 mm, a gain of 0.02).
            K[self._i0 : self._i0 + 2] = 0.0
        IKH = np.eye(self.n) - K @ H
        self.x = x + K @ nu
        self.P = IKH @ P @ IKH.T + K @ R @ K.T  # Joseph form
        self.t_k = t_acquired
        self.t_start = t_acquired if self.t_start is None else self.t_start
        self.taken += 1
        self.shape_known |= self.warm()
        if before is not None:
            self._start_blend(now, before)
        return True

    # --- the forecast --------------------------------------------------------------------
    def ready(self) -> bool:
        if self.t_k is None:
            return False
        return self.phase.ready() if self.config.use_ecg else True

    def state(self, t: float) -> np.ndarray:
        """(3, 4): the sphere's parameters (cx, cy, cz, r) [m] forecast at t [s], their rates
        [m/s] and accelerations [m/s^2], the blend in effect included."""
        return self._output(t)

    def sigma(self, t: float) -> float:
        """[m] 1-sigma of the forecast's surface along +z at the sphere's top (cz + r) at t,
        the model floor added."""
        x, P = self._predict(t)
        H, _ = self._measurement(x, t)
        h = H[2] + H[3]
        return float(math.sqrt(max(h @ P @ h, 0.0)) + self.config.model_floor)

    def flags(self, now: float) -> int:
        c = self.config
        f = 0
        if not self.ready() or not self.warm():
            f |= WARMING_UP
        if self.t_last_frame is None or now - self.t_last_frame > c.frames_lost:
            f |= FRAMES_LOST
        if self.refused_in_a_row >= c.outlier_burst:
            f |= OUTLIERS
        if now < self.ectopic_until:
            f |= ECTOPIC
        if c.use_ecg and (self.t_last_r is None or now - self.t_last_r > c.ecg_lost):
            f |= NO_ECG
        return f

    # --- the model -----------------------------------------------------------------------
    def _phase(self, x: np.ndarray, t: float, t_x: float):
        """(theta, theta', theta'', gain) at t of the state x, which refers to t_x; with the ECG
        the gain is that of t's beat."""
        i = self._i0
        if not self.config.use_ecg:
            return x[i] + x[i + 1] * (t - t_x), x[i + 1], 0.0, 1.0
        theta, w, wd = self.phase.theta(t, x[i])
        return theta, w, wd, x[i + 1] if self.phase.in_open_beat(t) else self._closed_gain

    def _dtheta(self, x: np.ndarray, t: float) -> float:
        """d theta / d x[i0] at t: without the ECG 1 (the phase itself); with it, by the open
        beat's interval (zero outside that beat; central differences of 0.1 ms)."""
        i = self._i0
        if not self.config.use_ecg:
            return 1.0
        if not self.phase.in_open_beat(t):
            return 0.0
        e = 1e-4
        up, down = self.phase.theta(t, x[i] + e)[0], self.phase.theta(t, x[i] - e)[0]
        return (up - down) / (2 * e)

    def _predict(self, t: float):
        """x and P propagated from the last frame's acquisition to t (unchanged before it):
        F = I but for each level's slope (and, without the ECG, the phase's rate) times the
        span d, applied as the row and column operations F P F^T amounts to."""
        if self.t_k is None or t <= self.t_k:
            return self.x.copy(), self.P.copy()
        d = t - self.t_k
        moved = self._levels if self.config.use_ecg else np.r_[self._levels, self._i0]
        x, P = self.x.copy(), self.P.copy()
        x[moved] += d * x[moved + 1]
        P[moved] += d * P[moved + 1]
        P[:, moved] += d * P[:, moved + 1]
        P += self._Q[0] * d + self._Q[1] * (d * d / 2) + self._Q[2] * (d**3 / 3)
        return x, P

    def _measurement(self, x: np.ndarray, t: float):
        """(H, h(x)) of the sphere's parameters at t for the state x propagated to t."""
        theta, _, _, gain = self._phase(x, t, t)
        dtheta = self._dtheta(x, t)
        kk = self._kk
        cos, sin = np.cos(kk * theta), np.sin(kk * theta)
        X = x[: self._i0].reshape(CHANNELS, self.per)
        a, b = X[:, 2::2], X[:, 3::2]
        f = a @ cos + b @ sin
        row = np.zeros(self.per)  # each channel's block of H (the same for all four)
        row[0], row[2::2], row[3::2] = 1.0, gain * cos, gain * sin
        H = np.zeros((CHANNELS, self.n))
        for j, o in enumerate(self._levels):
            H[j, o : o + self.per] = row
        i = self._i0
        H[:, i] = gain * dtheta * ((b * cos - a * sin) @ kk)
        if self.config.use_ecg and self.phase.in_open_beat(t):
            H[:, i + 1] = f
        return H, X[:, 0] + gain * f

    def _model(self, t: float) -> np.ndarray:
        """(3, 4) the model's value, rate and acceleration at t (no blend)."""
        theta, w, wd, gain = self._phase(self.x, t, self.t_k)
        kk = self._kk
        cos, sin = np.cos(kk * theta), np.sin(kk * theta)
        X = self.x[: self._i0].reshape(CHANNELS, self.per)
        a, b = gain * X[:, 2::2], gain * X[:, 3::2]
        f1 = (b * cos - a * sin) @ kk  # d f / d theta
        f2 = -((a * cos + b * sin) @ (kk * kk))
        out = np.empty((3, CHANNELS))
        out[0] = X[:, 0] + X[:, 1] * (t - self.t_k) + a @ cos + b @ sin
        out[1] = X[:, 1] + f1 * w
        out[2] = f2 * w * w + f1 * wd
        return out

    # --- the blend -----------------------------------------------------------------------
    def _output(self, t: float) -> np.ndarray:
        out = self._model(t)
        if self._blend_at is not None:
            out += _hermite_decay(self._blend, t - self._blend_at, self._blend_for)
        return out

    def _start_blend(self, now: float, before: np.ndarray) -> None:
        self._blend = before - self._model(now)
        self._blend_at = now
        self._blend_for = _blend_length(self._blend, self.config)


def _blend_length(start: np.ndarray, c: TrackerConfig) -> float:
    """[s] the shortest T in [blend_min, blend] over which _hermite_decay(start) keeps each
    parameter's jerk within jerk_limit. The quintic's third derivatives peak at 60, 36 and 9
    (value, rate and acceleration terms, in units of 1/T^3, 1/T^2, 1/T), so the jerk is at most
    60 |p| / T^3 + 36 |v| / T^2 + 9 |a| / T, which falls with T: bisected to 0.1 %."""
    p, v, a = np.abs(start).max(axis=1)

    def jerk(T):
        return 60 * p / T**3 + 36 * v / T**2 + 9 * a / T

    lo, hi = c.blend_min, c.blend
    if jerk(lo) <= c.jerk_limit or jerk(hi) > c.jerk_limit:
        return lo if jerk(lo) <= c.jerk_limit else hi
    while hi - lo > 1e-3 * lo:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if jerk(mid) <= c.jerk_limit else (mid, hi)
    return hi


def _hermite_decay(start: np.ndarray, t: float, T: float) -> np.ndarray:
    """(3, n): the quintic that starts at value, rate and acceleration start[0:3] and reaches
    zero with zero rate and acceleration at T, at time t (zero past T)."""
    if t >= T:
        return np.zeros_like(start)
    s = max(t, 0.0) / T
    # H0 = 1 - 10s^3 + 15s^4 - 6s^5, H1 = s - 6s^3 + 8s^4 - 3s^5,
    # H2 = (s^2 - 3s^3 + 3s^4 - s^5) / 2; rows: value, d/ds, d^2/ds^2.
    H0 = (
        1 - 10 * s**3 + 15 * s**4 - 6 * s**5,
        -30 * s**2 + 60 * s**3 - 30 * s**4,
        -60 * s + 180 * s**2 - 120 * s**3,
    )
    H1 = (
        s - 6 * s**3 + 8 * s**4 - 3 * s**5,
        1 - 18 * s**2 + 32 * s**3 - 15 * s**4,
        -36 * s + 96 * s**2 - 60 * s**3,
    )
    H2 = (
        (s**2 - 3 * s**3 + 3 * s**4 - s**5) / 2,
        (2 * s - 9 * s**2 + 12 * s**3 - 5 * s**4) / 2,
        (2 - 18 * s + 36 * s**2 - 20 * s**3) / 2,
    )
    # out[i] = (H0[i] p + H1[i] T v + H2[i] T^2 a) / T^i, the three rows at once
    return (
        np.array(
            [
                [H0[0], H1[0] * T, H2[0] * T * T],
                [H0[1] / T, H1[1], H2[1] * T],
                [H0[2] / (T * T), H1[2] / T, H2[2]],
            ]
        )
        @ start
    )
