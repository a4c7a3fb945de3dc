"""Replay of a daemon's log through the bound C++ core: the inputs each tick used (recorded in
proxy_state_t: joint sample and environment state by seq, their times on the run clock, the
configuration in effect, HOLD) are fed to the same real-time cycle, and its outputs compared
with the recorded ones."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import core
from .runlog import pose, read_events

# Fields compared bit for bit, with the cycle output they come from.
FIELDS = (
    "p_WT",
    "log_e",
    "e_p",
    "e_r",
    "F_T",
    "V_WD",
    "V_adm_T",
    "V_fb_T",
    "V_ff_T",
    "V_cmd_T",
    "status",
)


def cycle_values(out) -> dict:
    terms = out.terms
    return {
        "p_WT": out.X_WT[:3, 3],
        "log_e": terms.log_e,
        "e_p": terms.e_p,
        "e_r": terms.e_r,
        "F_T": out.F_T,
        "V_WD": out.V_d,
        "V_adm_T": terms.V_adm,
        "V_fb_T": terms.V_fb,
        "V_ff_T": terms.V_ff,
        "V_cmd_T": out.V_cmd_T,
        "status": out.status,
    }


def replay(
    log: Path,
    X_WT0=None,
    controller=None,
    haptic_rate=1000.0,
    control_rate=200.0,
    transport_delay=0.0,
) -> dict:
    """Replays `log`; returns {"cycles": n, "max_diff": {field: largest |recorded - replayed|}}.
    X_WT0 defaults to the first recorded proxy pose (exact when its orientation is the
    identity: quaternions round)."""
    from .device import load_model

    joints, envs, configs, proxies = {}, {}, {}, []
    for channel, m in read_events(log):
        if channel == "DVF_JOINT_STATE":
            joints[m.seq] = np.array(m.position)
        elif channel == "DVF_ENVIRONMENT":
            envs[m.seq] = m
        elif channel == "DVF_CONFIG":
            configs[m.seq] = m
        elif channel == "DVF_PROXY_STATE":
            proxies.append(m)
    if not proxies:
        raise ValueError(f"{log}: no proxy_state_t: nothing to replay")
    if X_WT0 is None:
        X_WT0 = pose(proxies[0].p_WT, proxies[0].quat_WT)
    kinds = {code: name for name, (code, _) in core.environment_kinds().items()}
    surface = core.MeasuredEnvironment()  # as the daemon's: a placeholder until the first state
    cycle = core.RtCycle(
        surface,
        X_WT0,
        controller=controller or core.ControllerConfig(),
        haptic_rate=haptic_rate,
        control_rate=control_rate,
        transport_delay=transport_delay,
        device=load_model(),
    )
    env_seq, config_seq = -1, -1
    diffs = dict.fromkeys(FIELDS, 0.0)
    for m in proxies:
        for i in range(m.num_ticks):
            if m.env_seq[i] != env_seq and m.env_seq[i] >= 0:
                e = envs[m.env_seq[i]]
                surface.set_state(kinds[e.kind], m.t_env[i], e.params, e.dparams, e.ddparams)
                env_seq = m.env_seq[i]
            if m.config_seq[i] != config_seq and m.config_seq[i] >= 0:
                cycle.configure(config_from(configs[m.config_seq[i]]))
                config_seq = m.config_seq[i]
            cycle.hold = bool(m.hold[i])
            if m.joint_seq[i] >= 0:
                if m.joint_seq[i] not in joints:
                    raise ValueError(
                        f"{log}: joint sample seq {m.joint_seq[i]}, fed at tick "
                        f"{m.tick + i}, is not in the log: it cannot be replayed"
                    )
                out = cycle.update(q=joints[m.joint_seq[i]], t_q=m.t_joint[i])
            else:
                out = cycle.update()
            if i == 0:
                assert out.tick == m.tick, (out.tick, m.tick)
                for name, value in cycle_values(out).items():
                    rec = np.asarray(getattr(m, name), float)
                    diffs[name] = max(diffs[name], float(np.max(np.abs(rec - np.asarray(value)))))
    return {"cycles": len(proxies), "max_diff": diffs}


def config_from(m) -> core.ControllerConfig:
    ff = {0: "none", 1: "dc", 2: "dft"}[m.feedforward]
    law = {1: "separate", 2: "double_geodesic", 3: "logarithmic"}[m.law]
    return core.ControllerConfig(
        k_p=m.k_p,
        k_r=m.k_r,
        c_r=m.c_r,
        c_p=m.c_p,
        feedforward=ff,
        law=law,
        v_max=m.v_max,
        w_max=m.w_max,
        a_max=m.a_max,
        alpha_max=m.alpha_max,
        blend_time=m.blend_time,
    )
