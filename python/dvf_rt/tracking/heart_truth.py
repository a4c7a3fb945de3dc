"""The true motion of a beating heart for scoring a tracker: a sphere whose centre and radius
follow a cardiac waveform under a varying heart rate, with respiration.

It is built to be no tracker's model (issue 25):
- a waveform of contraction, rapid filling, diastasis and atrial kick, low-passed at
  `harmonics` (12) harmonics, more than any filter here assumes;
- heart-rate variability as two processes: a slow one locked to respiration (+-5 %) and a
  beat-to-beat one (+-3 %, uniform white);
- systole keeps its length while diastole stretches or shrinks with the beat;
- beat-to-beat amplitude variation (3 % standard deviation);
- occasional ectopic beats: premature (at 65 % of the interval), weaker (60 %), lasting until
  the compensatory pause ends (two intervals after the last normal R-wave);
- respiration of two harmonics moving the centre.
Everything is drawn from one seed and sampled on a 0.2 ms grid, smoothed so that the motion is
smooth (a 15 ms Gaussian on the phase rate, 40 ms on the amplitude); R-waves are where the
phase crosses a whole beat."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

DT = 2e-4  # [s] grid step of the truth (linear interpolation on it is off by < 0.1 um)
_MARGIN = 3.0  # [s] grid before 0 and after the duration


def cardiac_waveform(theta: np.ndarray, harmonics: int) -> np.ndarray:
    """The radius' change [-] (its deepest contraction is -1) over one beat, theta in [0, 1)
    from the R-wave: contraction to theta 0.38, rapid filling to 0.6, diastasis to 0.85, the
    atrial kick to 1; the keyframes' piecewise cosine low-passed to `harmonics` harmonics."""
    keys = np.array(
        [[0.0, 0.0], [0.05, 0.05], [0.38, -1.0], [0.6, -0.2], [0.85, -0.12], [1.0, 0.0]]
    )
    grid = np.arange(4096) / 4096
    i = np.searchsorted(keys[:, 0], grid, side="right") - 1
    u = (grid - keys[i, 0]) / (keys[i + 1, 0] - keys[i, 0])
    shape = keys[i, 1] + (keys[i + 1, 1] - keys[i, 1]) * (1 - np.cos(np.pi * u)) / 2
    spectrum = np.fft.rfft(shape) / grid.size
    k = np.arange(1, harmonics + 1)
    c = 2 * spectrum[1 : harmonics + 1]
    arg = 2 * np.pi * np.outer(np.asarray(theta, float), k)
    return spectrum[0].real + np.cos(arg) @ c.real - np.sin(arg) @ c.imag


@dataclass
class HeartTruth:
    """The true heart over [0, duration] s (see the module's docstring); units m, s."""

    duration: float
    seed: int = 0
    center: tuple = (0.0, 0.0, 0.0)  # [m] centre at rest
    r0: float = 0.015  # [m] end-diastolic radius
    contraction: float = 0.0055  # [m] radius' deepest contraction
    lateral: tuple = (0.0012, 0.0006)  # [m] centre's cardiac sway along x, y
    heart_rate: float = 1.2  # [Hz] 72 beats/min
    systole: float = 0.32  # [s] R-wave to the end of contraction, beat after beat
    hrv_respiration: float = 0.05  # [-] slow heart-rate variation, locked to respiration
    hrv_beat: float = 0.03  # [-] beat-to-beat heart-rate variation (uniform)
    amplitude_spread: float = 0.03  # [-] standard deviation of a beat's amplitude
    ectopic_rate: float = 1 / 30  # [-] chance that a beat is ectopic
    breath_rate: float = 0.25  # [Hz] 15 breaths/min
    breath: tuple = (0.0005, 0.0, 0.003)  # [m] respiration's amplitude along x, y, z
    harmonics: int = 12  # [-] of the cardiac waveform

    def __post_init__(self):
        if not self.duration > 0:
            raise ValueError(f"HeartTruth: duration {self.duration} s, expected > 0")
        if not self.r0 > self.contraction * 1.2:
            raise ValueError("HeartTruth: r0 must exceed the contraction by a margin")
        rng = np.random.default_rng(self.seed)
        rr0 = 1 / self.heart_rate
        # Beats: interval and amplitude of each, from the start of the grid.
        t0 = -_MARGIN
        starts, lengths, amplitudes, ectopic = [], [], [], []
        t, previous_ectopic = t0, False
        while t < self.duration + _MARGIN:
            slow = 1 + self.hrv_respiration * math.sin(2 * math.pi * self.breath_rate * t)
            rr = rr0 / slow * (1 + rng.uniform(-self.hrv_beat, self.hrv_beat))
            amplitude = 1 + self.amplitude_spread * rng.standard_normal()
            if not previous_ectopic and rng.uniform() < self.ectopic_rate:
                # A premature R-wave after 65 % of the interval starts a weak beat (its filling
                # was cut short), whose compensatory pause ends two intervals after the last.
                starts += [t, t + 0.65 * rr]
                lengths += [0.65 * rr, 1.35 * rr]
                amplitudes += [amplitude, 0.6 * amplitude]
                ectopic += [False, True]
                t += 2 * rr
                previous_ectopic = True
                continue
            starts.append(t)
            lengths.append(rr)
            amplitudes.append(amplitude)
            ectopic.append(False)
            t += rr
            previous_ectopic = False
        starts, lengths = np.array(starts), np.array(lengths)
        self.t = np.arange(t0, self.duration + _MARGIN, DT)
        beat = np.clip(np.searchsorted(starts, self.t, side="right") - 1, 0, len(starts) - 1)
        # Phase rate [beats/s]: systole at its fixed length, diastole the rest of the beat.
        theta_s = self.systole / rr0
        in_systole = self.t - starts[beat] < self.systole
        rate = np.where(
            in_systole, theta_s / self.systole, (1 - theta_s) / (lengths[beat] - self.systole)
        )
        rate = _smooth(rate, 0.015)
        self._phase = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * DT)])
        amplitude = _smooth(np.array(amplitudes)[beat], 0.040)
        # The waveform tabulated over one beat (8192 points: linear interpolation is off by
        # less than 1e-5 of its amplitude) and looked up at every phase.
        table_theta = np.arange(8193) / 8192
        table = cardiac_waveform(table_theta, self.harmonics)
        shape = np.interp(self._phase % 1.0, table_theta, table)
        lateral = np.interp((self._phase + 0.15) % 1.0, table_theta, table)
        psi = 2 * math.pi * self.breath_rate * self.t
        breath = np.sin(psi) + 0.2 * np.sin(2 * psi + 0.5)
        c = np.asarray(self.center, float)
        b = np.asarray(self.breath, float)
        self._params = np.stack(
            [
                c[0] + b[0] * breath + self.lateral[0] * amplitude * lateral,
                c[1] + b[1] * breath + self.lateral[1] * amplitude * shape,
                c[2] + b[2] * breath,
                self.r0 + self.contraction * amplitude * shape,
            ]
        )  # (4, n): each row contiguous, for np.interp
        # R-waves: where the phase crosses a whole beat; which of them are ectopic.
        whole = np.arange(1, math.floor(self._phase[-1]) + 1)
        self.r_waves = np.interp(whole, self._phase, self.t)
        self.ectopic = np.array(ectopic)[
            np.clip(np.searchsorted(starts, self.r_waves + 0.05) - 1, 0, len(starts) - 1)
        ]
        inside = (self.r_waves >= 0) & (self.r_waves <= self.duration)
        self.r_waves, self.ectopic = self.r_waves[inside], self.ectopic[inside]

    def params(self, t) -> np.ndarray:
        """Sphere (cx, cy, cz, r) [m] at time(s) t: shape (..., 4)."""
        t = np.asarray(t, float)
        return np.stack([np.interp(t, self.t, row) for row in self._params], axis=-1)

    def rates(self, t, order: int = 1) -> np.ndarray:
        """The parameters' time derivative of `order` (1 or 2) at t, by central differences on
        the grid (their error is far below the motion's: the motion is smooth on 15 ms)."""
        h = {1: 5 * DT, 2: 20 * DT}[order]
        t = np.asarray(t, float)
        if order == 1:
            return (self.params(t + h) - self.params(t - h)) / (2 * h)
        return (self.params(t + h) - 2 * self.params(t) + self.params(t - h)) / (h * h)

    def phase(self, t) -> np.ndarray:
        """The cardiac phase [beats] at t: whole numbers at the R-waves."""
        return np.interp(t, self.t, self._phase)


def _smooth(x: np.ndarray, sigma: float) -> np.ndarray:
    """x convolved with a unit Gaussian of `sigma` [s] (edges padded with their value)."""
    n = int(4 * sigma / DT)
    k = np.exp(-0.5 * (np.arange(-n, n + 1) * DT / sigma) ** 2)
    padded = np.concatenate([np.full(n, x[0]), x, np.full(n, x[-1])])
    return np.convolve(padded, k / k.sum(), mode="valid")
