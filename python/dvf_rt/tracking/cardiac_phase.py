"""The cardiac phase from the ECG's R-waves: theta(t) in beats, 0 at an R-wave and 1 at the
next, with its first two time derivatives.

Systole keeps its length from beat to beat while diastole takes up the rest (Bebek and
Cavusoglu's premise for prediction with the ECG): the phase runs at the nominal rate 1 / RR0
for the first `systole` seconds after the R-wave and then at the rate that ends the beat at its
interval L, the change of rate spread over `transition` seconds by a quintic smoothstep. L is
the beat's own interval once its closing R-wave is known; for the beat in progress it is given
(the tracker estimates it from the images, starting from predicted_interval()). Past 1 the
phase saturates smoothly (a softplus of width `saturation`): a late beat waits in end-diastole
instead of starting the next one."""

from __future__ import annotations

import bisect
import math

import numpy as np

FITTED = 12  # [-] normal intervals the respiratory fit takes (about two breaths)
BREATH_RATES = np.arange(0.10, 0.50, 0.005)  # [Hz] searched: 6 to 30 breaths a minute


class CardiacPhase:
    def __init__(
        self,
        heart_rate: float = 1.2,
        systole: float = 0.30,
        transition: float = 0.06,
        saturation: float = 0.01,
    ):
        if not heart_rate > 0 or not 0 < systole < 0.8 / heart_rate:
            raise ValueError(
                f"CardiacPhase: heart_rate {heart_rate} Hz and systole {systole} s: expected a "
                "positive rate and a systole shorter than 80 % of its interval"
            )
        self.rr0 = 1.0 / heart_rate  # [s] nominal interval, then the long-run mean
        self.systole = systole
        self.transition = transition
        self.saturation = saturation
        self.beats: list[float] = []  # [s] R-wave times, in order
        self.premature: list[bool] = []

    def add_r_wave(self, t: float) -> bool:
        """Record an R-wave at t [s] (ignored unless after the last one). Returns whether it
        came premature: before 80 % of the typical interval (an ectopic beat)."""
        if self.beats and t <= self.beats[-1]:
            return False
        early = bool(self.beats) and t - self.beats[-1] < 0.8 * self.typical_interval()
        if self.beats and not early:
            self.rr0 += (t - self.beats[-1] - self.rr0) / 20.0
        self.beats.append(t)
        self.premature.append(early)
        return early

    def ready(self) -> bool:
        return len(self.beats) >= 2

    def typical_interval(self) -> float:
        """[s] the median of the last seven intervals (an ectopic beat and its pause do not
        move it), or RR0 before there is one."""
        rr = np.diff(self.beats[-8:])
        return float(np.median(rr)) if len(rr) else self.rr0

    def predicted_interval(self) -> float:
        """[s] the next beat's: the respiratory fit's (respiratory_interval) once it has its
        intervals, else the last interval; the typical one instead if that lies over 15 % from
        it, or if the last beat came premature or followed one."""
        typical = self.typical_interval()
        if (
            len(self.beats) < 2
            or self.premature[-1]
            or (len(self.premature) >= 2 and self.premature[-2])
        ):
            return typical
        guess = self.respiratory_interval()
        if guess is None:
            guess = self.beats[-1] - self.beats[-2]
        return guess if abs(guess - typical) < 0.15 * typical else typical

    def respiratory_interval(self) -> float | None:
        """[s] the next beat's interval from the heart rate's respiratory variation: a sinusoid
        plus a constant fitted by least squares to the last FITTED normal intervals (neither
        premature nor a compensatory pause), at the breathing rate in BREATH_RATES that fits
        them best, read at the next beat's middle; None with fewer than FITTED. (The last
        interval alone lags a variation locked to respiration: the tracking experiment's page
        scores both on the truth's beats.)"""
        b, premature = np.asarray(self.beats), np.asarray(self.premature)
        normal = ~premature[:-1] & ~premature[1:]
        if normal.sum() < FITTED:
            return None
        length = np.diff(b)[normal][-FITTED:]
        # times from the next beat's middle, where the fit is read
        mid = (b[:-1][normal][-FITTED:] + length / 2) - (b[-1] + self.typical_interval() / 2)
        arg = 2 * np.pi * BREATH_RATES[:, None] * mid  # (rates, intervals)
        A = np.stack([np.ones_like(arg), np.sin(arg), np.cos(arg)], axis=-1)
        try:
            c = np.linalg.solve(
                A.transpose(0, 2, 1) @ A, (A.transpose(0, 2, 1) @ length)[..., None]
            )
        except np.linalg.LinAlgError:
            return None
        residual = np.sum((A @ c - length[:, None]) ** 2, axis=(1, 2))
        best = c[np.argmin(residual), :, 0]
        return float(best[0] + best[2])  # at time 0: sin 0 = 0, cos 0 = 1

    def premature_at(self, t: float) -> bool:
        """Whether the beat that t falls in came premature."""
        i = bisect.bisect_right(self.beats, t) - 1
        return i >= 0 and self.premature[i]

    def in_open_beat(self, t: float) -> bool:
        """Whether t falls in the beat in progress (after the newest R-wave)."""
        return bool(self.beats) and t >= self.beats[-1]

    def theta(self, t: float, open_interval: float) -> tuple[float, float, float]:
        """(theta [beats], theta' [1/s], theta'' [1/s^2]) at t >= the first R-wave, the beat in
        progress taken to last open_interval [s]."""
        i = bisect.bisect_right(self.beats, t) - 1
        if i < 0:
            raise ValueError(f"CardiacPhase.theta: t = {t} s precedes the first R-wave")
        tau = t - self.beats[i]
        L = self.beats[i + 1] - self.beats[i] if i + 1 < len(self.beats) else open_interval
        S, w = self.systole, self.transition
        r_s = 1.0 / self.rr0
        r_d = r_s + (1.0 - r_s * L) / max(L - S, 0.25 * L)
        u = min(max((tau - S + w / 2) / w, 0.0), 1.0)
        G = u**6 - 3 * u**5 + 2.5 * u**4 + max((tau - S + w / 2) / w - 1.0, 0.0)
        raw = r_s * tau + (r_d - r_s) * w * G
        rate = r_s + (r_d - r_s) * (6 * u**5 - 15 * u**4 + 10 * u**3)
        rate_dot = (r_d - r_s) * (30 * u**4 - 60 * u**3 + 30 * u**2) / w
        # theta = 1 - c ln(1 + exp((1 - raw) / c)): raw below 1, 1 beyond (smoothly).
        c = self.saturation
        z = (1.0 - raw) / c
        theta = 1.0 - c * (max(z, 0.0) + math.log1p(math.exp(-abs(z))))  # ln(1 + e^z)
        sig = 0.5 * (1 + math.tanh(z / 2))  # d theta / d raw
        return theta, sig * rate, sig * rate_dot - sig * (1 - sig) / c * rate * rate
