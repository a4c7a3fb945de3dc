"""The real-time cycle (cycle/rt_cycle.hpp) in plain numpy, on its nominal path: a device with
the Savitzky-Golay estimator (eq. 29), the beating sphere, the logarithmic law with dft
feed-forward (its forecast pose by one fixed-point step) and the speed and acceleration limits
(eqs. 19-23), no transport delay, the proxy (eq. 28). The fault paths (rejected samples, gaps,
HOLD, the stop ramp) are left out: the tests of the core check those by their invariants."""

from __future__ import annotations

import numpy as np

from . import se3
from .device import fk_frames, friction_torque, rne, spatial_jacobian


class SavitzkyGolay:
    """q, qd, qdd at the centre of the last `window` kept samples (every `downsample`-th)."""

    def __init__(self, window=41, order=4, downsample=5, rate=1000.0):
        h = (window - 1) // 2
        dt = downsample / rate
        A = ((np.arange(window) - h) * dt)[:, None] ** np.arange(order + 1)[None, :]
        P = np.linalg.pinv(A)
        self.C = np.stack([P[0], P[1], 2.0 * P[2]])
        self.window, self.downsample = window, downsample
        self.samples: list[np.ndarray] = []
        self.count = -1

    def push(self, q) -> bool:
        """True when the sample was kept and the window is full (a new estimate)."""
        self.count += 1
        if self.count % self.downsample:
            return False
        self.samples.append(np.asarray(q, float))
        if len(self.samples) > self.window:
            self.samples.pop(0)
        return len(self.samples) == self.window


class Estimator:
    """The surgeon's wrench from the joints: J^T F = M qdd + C qd + tau_f by damped least
    squares on J' = diag(I, I / L) J (eq. 29), F in the stylus frame."""

    def __init__(self, links, length_scale=0.1, damping=0.05, threshold=0.05, **sg):
        self.links, self.L, self.damping, self.eps = links, length_scale, damping, threshold
        self.sg = SavitzkyGolay(**sg)
        self.F_S, self.X_BS = np.zeros(6), np.eye(4)
        self.ready = False

    def push(self, q) -> None:
        if not self.sg.push(q):
            return
        q_f, qd_f, qdd_f = self.sg.C @ np.array(self.sg.samples)
        frames = fk_frames(self.links, q_f)  # once, for both
        tau = rne(self.links, q_f, qd_f, qdd_f, np.zeros(3), frames) + friction_torque(
            self.links, qd_f
        )
        J, g = spatial_jacobian(self.links, q_f, frames)
        D = np.r_[np.ones(3), np.full(3, 1.0 / self.L)]
        Js = D[:, None] * J
        A = Js @ Js.T
        s_min = np.sqrt(max(0.0, np.linalg.eigvalsh(A)[0]))
        lam2 = self.damping**2 * (1.0 - (s_min / self.eps) ** 2) if s_min < self.eps else 0.0
        F_B = np.linalg.solve(A + lam2 * np.eye(6), Js @ tau) * D
        self.F_S = se3.adjoint(g).T @ F_B  # F^b = Ad_g^T F^s
        self.X_BS = g
        self.ready = True


class BeatingSphere:
    """r(t) = r0 + dr sin(w t) about a fixed centre; the reference of eq. 15 with V_d = r' n."""

    def __init__(self, center, r0, dr, w):
        self.c, self.r0, self.dr, self.w = np.asarray(center, float), r0, dr, w

    def reference(self, g, t):
        d = g[:3, 3] - self.c
        n = d / np.sqrt(d @ d)
        a = g[:3, 2]
        k = se3.cross(a, n)
        s = np.sqrt(k @ k)
        R_swing = se3.so3_exp(np.arctan2(s, a @ n) / s * k) if s > 0.0 else np.eye(3)
        g_d = np.eye(4)
        g_d[:3, :3] = R_swing @ g[:3, :3]
        g_d[:3, 3] = self.c + (self.r0 + self.dr * np.sin(self.w * t)) * n
        V_d = np.r_[np.zeros(3), self.dr * self.w * np.cos(self.w * t) * g_d[:3, 2]]
        return g_d, V_d


def _limit(x, limit):
    n = np.sqrt(x @ x)
    return limit / n if limit > 0.0 and n > limit else 1.0


class Law:
    """V = K_c C^b F + K_p-log feedback + Ad_{g^-1} V_d, then the speed and acceleration
    limits (eqs. 19-23)."""

    def __init__(self, k_p, k_r, c_r, c_p, v_max, w_max, a_max, alpha_max):
        self.k_p, self.k_r, self.c_r, self.c_p = k_p, k_r, c_r, c_p
        self.v_max, self.w_max, self.a_max, self.alpha_max = v_max, w_max, a_max, alpha_max
        self.V_prev = np.zeros(6)

    def update(self, g, g_d, V_d, F_T, T, commit=True):
        """The limited command; with commit=False a preview that changes nothing."""
        Ad_inv = se3.adjoint(se3.inverse(g))
        x, y, z, p = g_d[:3, 0], g_d[:3, 1], g_d[:3, 2], g_d[:3, 3]
        S = np.column_stack([np.r_[0, 0, 0, x], np.r_[0, 0, 0, y], np.r_[z, se3.cross(p, z)]])
        S_b = Ad_inv @ S  # eq. 18
        CF = S_b @ (S_b.T @ F_T)
        e = se3.log(se3.inverse(g_d) @ g)
        V = np.r_[self.c_r * CF[:3], self.c_p * CF[3:]]
        V = V + np.r_[-self.k_p * self.k_r * e[:3], -self.k_p * e[3:]] + Ad_inv @ V_d
        V = V * min(_limit(V[:3], self.w_max), _limit(V[3:], self.v_max))
        dV = V - self.V_prev
        s = min(_limit(dV[:3], self.alpha_max * T), _limit(dV[3:], self.a_max * T))
        if s < 1.0:
            V = self.V_prev + s * dV
        if commit:
            self.V_prev = V
        return V


class Cycle:
    """One haptic tick: estimator, (every `ratio` ticks) the law at the dft forecast, proxy."""

    def __init__(self, links, sphere, law, X_WT0, haptic_rate=1000.0, control_rate=200.0):
        self.est = Estimator(links, rate=haptic_rate)
        self.sphere, self.law = sphere, law
        self.g = np.array(X_WT0, float)
        self.dt = 1.0 / haptic_rate
        self.ratio = round(haptic_rate / control_rate)
        self.T = self.ratio * self.dt
        self.V = np.zeros(6)
        self.k = 0

    def update(self, q):
        k, self.k = self.k, self.k + 1
        t = k * self.dt
        self.est.push(q)
        F_T = np.zeros(6)
        if self.est.ready:
            R_TS = self.g[:3, :3].T @ self.est.X_BS[:3, :3]
            F_T = np.r_[R_TS @ self.est.F_S[:3], R_TS @ self.est.F_S[3:]]
        if k % self.ratio == 0:
            # dft: the pose half a period ahead under the command about to be issued, found by
            # one fixed-point step from the command in effect
            t_ref = t + 0.5 * self.T
            forecast = self.g @ se3.exp(0.5 * self.T * self.V)
            g_d, V_d = self.sphere.reference(forecast, t_ref)
            V_next = self.law.update(forecast, g_d, V_d, F_T, self.T, commit=False)
            forecast = self.g @ se3.exp(0.5 * self.T * V_next)
            g_d, V_d = self.sphere.reference(forecast, t_ref)
            self.V = self.law.update(forecast, g_d, V_d, F_T, self.T)
        g = self.g @ se3.exp(self.dt * self.V)
        R = g[:3, :3]
        g[:3, :3] = 0.5 * R @ (3.0 * np.eye(3) - R.T @ R)
        self.g = g
        return F_T, self.V
