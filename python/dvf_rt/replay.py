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


def daemon_settings(log: Path) -> tuple[dict, str]:
    """The cycle's settings for replaying `log`, from the daemon configuration recorded in its
    manifest (dvf-rt up records it); without one, the defaults. Returns (settings, where from)."""
    import json

    try:
        import tomllib
    except ModuleNotFoundError:  # Python < 3.11
        import tomli as tomllib

    manifest = Path(str(log) + ".json")
    text = None
    if manifest.exists():
        text = json.loads(manifest.read_text()).get("configuration", {}).get("text")
    if not text:
        return {}, (
            "no daemon configuration recorded (not a dvf-rt up log): the defaults are "
            "assumed and the start pose is the first proxy state's (exact for the identity)"
        )
    cfg = tomllib.loads(text)
    c, t, p = cfg.get("controller", {}), cfg.get("timing", {}), cfg.get("proxy", {})
    settings = {
        "controller": core.ControllerConfig(**c),
        "haptic_rate": t.get("haptic_rate", 1000.0),
        "control_rate": t.get("control_rate", 200.0),
        "transport_delay": t.get("transport_delay", 0.0),
        "estimator": cfg.get("estimator", {}).get("mode", "sg"),
    }
    if "position" in p and "rpy" in p:
        X = np.eye(4)
        X[:3, :3] = core.rotation_from_rpy(p["rpy"])
        X[:3, 3] = p["position"]
        settings["X_WT0"] = X
    return settings, f"the daemon configuration recorded in {manifest.name}"


def replay(
    log: Path,
    X_WT0=None,
    controller=None,
    haptic_rate=1000.0,
    control_rate=200.0,
    transport_delay=0.0,
    estimator="sg",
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
        estimator=estimator,
    )
    env_seq, config_seq = -1, -1
    diffs = dict.fromkeys(FIELDS, 0.0)
    stopped = None
    for n, m in enumerate(proxies):
        if m.tick != cycle.tick:  # a control cycle is missing: its ticks' inputs are unknown
            stopped = (
                f"the control cycle at tick {cycle.tick} is not in the log (the next one "
                f"is at tick {m.tick}): replayed the {n} cycles before it"
            )
            break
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
                for name, value in cycle_values(out).items():
                    rec = np.asarray(getattr(m, name), float)
                    diffs[name] = max(diffs[name], float(np.max(np.abs(rec - np.asarray(value)))))
    replayed = len(proxies) if stopped is None else n
    return {"cycles": replayed, "max_diff": diffs, "stopped": stopped}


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
