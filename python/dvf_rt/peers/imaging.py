"""The simulated imaging peer: the true heart (tracking/heart_truth.py) seen by a modality
(tracking/imaging.py), published as an imaging pipeline and an ECG monitor would.

Contract (docs/environment.md): observation_t on DVF_OBSERVATION when each frame becomes
available (its acquisition stamped in utime_acquired, `latency` earlier); ecg_t on DVF_ECG
for each R-wave, ecg_latency after it; the true sphere as environment_t on
DVF_ENVIRONMENT_TRUTH at `truth_rate`, for scoring only. All stamps are the wall clock, the
truth's zero at the peer's start."""

from __future__ import annotations

import numpy as np

from ..tracking.imaging import Frame, ecg_beats, frames


def observation_message(frame: Frame, modality: str, wall0: int, stamp_offset: float = 0.0):
    """observation_t of `frame`; its acquisition stamped `stamp_offset` [s] late (a pipeline
    whose stamps are off by that: latency calibration's subject)."""
    from ..lcmtypes import observation_t

    m = observation_t()
    m.seq = frame.seq
    m.utime_acquired = wall0 + int(round((frame.t_acquired + stamp_offset) * 1e6))
    m.modality = modality
    m.kind = observation_t.SURFACE
    m.sigma = float(frame.sigma)
    m.num_points = len(frame.points_I)
    m.x, m.y, m.z = ([float(v) for v in frame.points_I[:, i]] for i in range(3))
    return m


def ecg_message(seq: int, t_r: float, wall0: int, heart_rate: float):
    from ..lcmtypes import ecg_t

    m = ecg_t()
    m.seq = seq
    m.utime_r_wave = wall0 + int(round(t_r * 1e6))
    m.heart_rate = float(heart_rate)
    return m


def truth_message(truth, t: float, seq: int, utime: int):
    from .environment import environment_message

    state = {
        "kind": "sphere",
        "t_env": t,
        "params": truth.params(t),
        "dparams": truth.rates(t, 1),
        "ddparams": truth.rates(t, 2),
    }
    return environment_message(state, seq, utime)


def run_imaging(
    lc,
    channels: dict,
    truth,
    mod,
    X_IW,
    stop,
    seed=0,
    truth_rate=200.0,
    pauses=(),
    outlier_bursts=(),
    drops=(),
    ecg_pauses=(),
    stamp_offset=0.0,
) -> dict:
    """Publish until the truth's duration ends or stop(): channels maps "observation", "ecg"
    and "environment_truth" to their channels. pauses: (AT, FOR) spans in which nothing of the
    imaging is sent (a stalled pipeline; the ECG goes on); drops: spans of lost frames;
    outlier_bursts: spans of displaced frames; ecg_pauses: spans without R-waves. Returns
    counts of what was sent."""
    from .clock import Periodic, wall_utime

    seen = frames(truth, mod, X_IW, seed=seed, outlier_bursts=outlier_bursts, drops=drops)
    r_waves, r_known = ecg_beats(truth, mod)
    r_rr = np.diff(np.r_[r_waves[0] - 1 / truth.heart_rate, r_waves])
    clock = Periodic(1000.0)  # frames and R-waves go out within a millisecond
    every = max(1, round(1000.0 / truth_rate))
    wall0 = wall_utime()
    sent = {"frames": 0, "r_waves": 0, "truth": 0}
    f = r = 0
    while not stop() and clock.elapsed() < truth.duration:
        utime = wall_utime()
        t = 1e-6 * (utime - wall0)
        stalled = any(a <= t < a + n for a, n in pauses)
        while f < len(seen) and seen[f].t_available <= t:
            if not stalled:
                m = observation_message(seen[f], mod.name, wall0, stamp_offset)
                m.utime = utime
                lc.publish(channels["observation"], m.encode())
                sent["frames"] += 1
            f += 1
        while r < len(r_waves) and r_known[r] <= t:
            if not any(a <= r_waves[r] < a + n for a, n in ecg_pauses):
                m = ecg_message(r, r_waves[r], wall0, 60.0 / r_rr[r])
                m.utime = utime
                lc.publish(channels["ecg"], m.encode())
                sent["r_waves"] += 1
            r += 1
        if clock.k % every == 0:
            msg = truth_message(truth, t, sent["truth"], utime)
            lc.publish(channels["environment_truth"], msg.encode())
            sent["truth"] += 1
        clock.wait()
    return sent
