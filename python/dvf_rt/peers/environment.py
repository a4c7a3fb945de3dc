"""The deforming-environment generator: constraint states with exact time derivatives.

Each profile maps a time t [s] to the state environment_t carries: the parameters of the
constraint at t and their first and second derivatives (lcm_types/environment_t.lcm)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import core


@dataclass
class HeartProfile:
    """A beating heart: a sphere whose radius follows the cardiac cycle's first harmonics,
    r(t) = r0 + sum_k a_k sin(k w_h t + phi_k), while respiration moves it along z by
    a_resp sin(w_resp t). Defaults: 72 beats/min, harmonics of 2.5, 1.0 and 0.4 mm, and
    15 breaths/min of 3 mm (the order of the motion of a beating-heart surface)."""

    center: tuple = (0.0, 0.0, 0.0)  # [m]
    r0: float = 0.015  # [m]
    heart_rate: float = 1.2  # [Hz] 72 beats/min
    harmonics: tuple = (0.0025, 0.0010, 0.0004)  # [m] amplitude of harmonic k = 1, 2, 3
    phases: tuple = (0.0, 0.6, 1.3)  # [rad]
    breath_rate: float = 0.25  # [Hz] 15 breaths/min
    breath: float = 0.003  # [m] along z
    _w: float = field(init=False, repr=False)

    def __post_init__(self):
        if not self.r0 > sum(abs(a) for a in self.harmonics):
            raise ValueError("HeartProfile: r0 must exceed the sum of the harmonics' amplitudes")
        self._w = 2 * math.pi * self.heart_rate

    def state(self, t: float) -> dict:
        r, dr, ddr = self.r0, 0.0, 0.0
        for k, (a, phi) in enumerate(zip(self.harmonics, self.phases), start=1):
            wk = k * self._w
            r += a * math.sin(wk * t + phi)
            dr += a * wk * math.cos(wk * t + phi)
            ddr -= a * wk * wk * math.sin(wk * t + phi)
        wb = 2 * math.pi * self.breath_rate
        c = np.array(self.center, float)
        c[2] += self.breath * math.sin(wb * t)
        dc = np.array([0.0, 0.0, self.breath * wb * math.cos(wb * t)])
        ddc = np.array([0.0, 0.0, -self.breath * wb * wb * math.sin(wb * t)])
        return {
            "kind": "sphere",
            "t_env": t,
            "params": np.r_[c, r],
            "dparams": np.r_[dc, dr],
            "ddparams": np.r_[ddc, ddr],
        }


@dataclass
class CircleProfile:
    """A circle of radius r0 + dr sin(w t) about `center`, normal `normal`: a curve (eq. 14)."""

    center: tuple = (0.0, 0.0, 0.0)  # [m]
    normal: tuple = (0.0, 0.0, 1.0)  # [-]
    r0: float = 0.02  # [m]
    dr: float = 0.005  # [m]
    w: float = 5.0  # [rad/s]

    def state(self, t: float) -> dict:
        n = np.asarray(self.normal, float) / np.linalg.norm(self.normal)
        s, c = math.sin(self.w * t), math.cos(self.w * t)
        return {
            "kind": "circle",
            "t_env": t,
            "params": np.r_[self.center, n, self.r0 + self.dr * s],
            "dparams": np.r_[np.zeros(6), self.dr * self.w * c],
            "ddparams": np.r_[np.zeros(6), -self.dr * self.w * self.w * s],
        }


def make_profile(kind: str, **kw):
    """An object with state(t) for `kind`: sphere (r0, dr, w, center), plane (point, normal,
    amplitude, w), ellipsoid (a0, da, w, center), circle (center, normal, r0, dr, w) or heart
    (HeartProfile's fields)."""
    if kind == "sphere":
        return core.Sphere(
            kw.get("center", (0.0, 0.0, 0.0)),
            kw.get("r0", 0.015),
            kw.get("dr", 0.005),
            kw.get("w", 5.0),
        )
    if kind == "plane":
        return core.MovingPlane(
            kw.get("point", (0.0, 0.0, 0.015)),
            kw.get("normal", (0.0, 0.0, 1.0)),
            kw.get("amplitude", 0.003),
            kw.get("w", 5.0),
        )
    if kind == "ellipsoid":
        return core.Ellipsoid(
            kw.get("center", (0.0, 0.0, 0.0)),
            np.eye(3),
            kw.get("a0", (0.02, 0.016, 0.015)),
            kw.get("da", (0.002, 0.002, 0.003)),
            kw.get("w", 5.0),
        )
    if kind == "heart":
        return HeartProfile(**kw)
    if kind == "circle":
        return CircleProfile(**kw)
    raise ValueError(
        f"make_profile: kind '{kind}' is not one of sphere, plane, ellipsoid, circle, heart"
    )


def environment_message(state: dict, seq: int, utime: int):
    """environment_t of a state dict."""
    from ..lcmtypes import environment_t

    codes = core.environment_kinds()
    msg = environment_t()
    msg.utime = utime
    msg.seq = seq
    msg.t_env = float(state["t_env"])
    msg.kind = codes[state["kind"]][0]
    msg.num_params = len(state["params"])
    msg.params = [float(x) for x in state["params"]]
    msg.dparams = [float(x) for x in state["dparams"]]
    msg.ddparams = [float(x) for x in state["ddparams"]]
    return msg


def run_generator(lc, channel: str, profile, rate: float, duration: float, stop, pauses=()) -> int:
    """Publish profile.state(t) at `rate` Hz until `duration` [s] (0: forever) or stop(),
    except during each (start, length) [s] of `pauses`: a stalled generator."""
    from .clock import Periodic, wall_utime

    clock = Periodic(rate)
    wall0 = wall_utime()  # [us] the profile's zero on the wall clock
    seq = 0
    while not stop() and (duration <= 0 or clock.elapsed() < duration):
        # The state at the instant it is stamped, both from one reading: utime and t_env name
        # the same moment (two clocks read one after the other were 0.2-0.4 ms apart when the
        # peer was preempted between them, which put a state's sphere 40-85 um off its stamp).
        utime = wall_utime()
        t = 1e-6 * (utime - wall0)
        if not any(start <= t < start + length for start, length in pauses):
            lc.publish(channel, environment_message(profile.state(t), seq, utime).encode())
        seq += 1
        clock.wait()
    return seq
