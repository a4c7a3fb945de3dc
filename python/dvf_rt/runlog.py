"""A daemon run read back from its LCM log: the proxy states as arrays, the status reports,
and the errors measured against the true reference of the logged environment (not against the
daemon's forecast), with the same metrics as simulate()."""

from __future__ import annotations

import math
import struct
from pathlib import Path

import numpy as np

from . import core
from .channels import (
    COMMAND_CHANNEL,
    CONFIG_CHANNEL,
    DEVICE_COMMAND_CHANNEL,
    ECG_CHANNEL,
    ENVIRONMENT_CHANNEL,
    ENVIRONMENT_TRUTH_CHANNEL,
    JOINT_STATE_CHANNEL,
    OBSERVATION_CHANNEL,
    PROXY_STATE_CHANNEL,
    STATUS_CHANNEL,
)
from .codes import ARMED, safety_names
from .renamed import RenamedKeys


def quat_to_matrix(q) -> np.ndarray:
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def pose(p, q) -> np.ndarray:
    g = np.eye(4)
    g[:3, :3] = quat_to_matrix(q)
    g[:3, 3] = p
    return g


def message_types() -> dict:
    """Channel -> message type, for the default channel names."""
    from . import lcmtypes

    return {
        PROXY_STATE_CHANNEL: lcmtypes.proxy_state_t,
        STATUS_CHANNEL: lcmtypes.status_t,
        ENVIRONMENT_CHANNEL: lcmtypes.environment_t,
        JOINT_STATE_CHANNEL: lcmtypes.joint_state_t,
        CONFIG_CHANNEL: lcmtypes.controller_config_t,
        COMMAND_CHANNEL: lcmtypes.command_t,
        DEVICE_COMMAND_CHANNEL: lcmtypes.device_command_t,
        OBSERVATION_CHANNEL: lcmtypes.observation_t,
        ECG_CHANNEL: lcmtypes.ecg_t,
        ENVIRONMENT_TRUTH_CHANNEL: lcmtypes.environment_t,
    }


def read_events(path: Path, channels=None):
    """(channel, decoded message) for each intact event of a log, in order (up to the first
    damage, which logfile.scan locates; messages that do not decode are left out)."""
    from .logfile import scan

    types = message_types()
    for event in scan(path).events:
        cls = types.get(event.channel)
        if cls is None or (channels and event.channel not in channels):
            continue
        try:
            yield event.channel, cls.decode(event.data)
        except (ValueError, OSError, struct.error, IndexError, OverflowError, MemoryError):
            continue  # lcm-gen's Python decoders fail in these ways on bytes that are not one


def usable_environment(m) -> bool:
    """Whether the daemon could have used environment_t `m`: a known kind with its number of
    parameters, every one finite (junk that happens to decode is not)."""
    counts = {code: n for code, n in core.environment_kinds().values()}
    values = [*m.params, *m.dparams, *m.ddparams]
    return counts.get(m.kind) == m.num_params and all(math.isfinite(v) for v in values)


def load_run(path: Path, run_id: int | None = None) -> dict:
    """Arrays of a daemon run: one row per proxy_state_t (control cycle), plus the status
    reports and the environment states by seq (the first usable one of each seq, in the order
    they arrived, as the daemon took them). With `run_id`, that daemon run's proxy states and
    status only (a log may hold another daemon's too)."""
    proxies, statuses, envs, truth = [], [], {}, []
    for channel, m in read_events(path):
        if channel == PROXY_STATE_CHANNEL and run_id in (None, m.run_id):
            proxies.append(m)
        elif channel == STATUS_CHANNEL and m.component == "dvf-rtd" and run_id in (None, m.run_id):
            statuses.append(m)
        elif channel == ENVIRONMENT_CHANNEL and m.seq not in envs and usable_environment(m):
            envs[m.seq] = m
        elif channel == ENVIRONMENT_TRUTH_CHANNEL and m.kind == m.SPHERE and m.num_params == 4:
            truth.append(m)
    if not proxies:
        run = "" if run_id is None else f" of run {run_id}"
        raise ValueError(f"{path}: no proxy_state_t{run} in the log: did the daemon run?")
    run = {
        "t": np.array([m.t for m in proxies]),
        "tick": np.array([m.tick for m in proxies]),
        "X_WT": np.array([pose(m.p_WT, m.quat_WT) for m in proxies]),
        "X_WD_forecast": np.array([pose(m.p_WD, m.quat_WD) for m in proxies]),
        "F_T": np.array([m.F_T for m in proxies]),
        "V_adm": np.array([m.V_adm_T for m in proxies]),
        "V_fb": np.array([m.V_fb_T for m in proxies]),
        "V_cmd": np.array([m.V_cmd_T for m in proxies]),
        "safety": np.array([m.safety for m in proxies]),
        "wake_max": np.array([max(m.wake, default=0.0) for m in proxies]),
        "status": np.array([m.status for m in proxies], dtype=np.uint32),
        "env_seq": np.array([m.env_seq[0] for m in proxies]),
        "t_env": np.array([m.t_env[0] for m in proxies]),
        "proxy_states": proxies,
        "statuses": statuses,
        "environments": envs,
    }
    run.update(true_errors(run))
    if truth:  # an imaging peer's true heart: the tool against the true surface
        run["e_true"] = true_surface_errors(proxies, truth)
    renamed = {"g": "X_WT", "g_d": "X_WD", "g_d_forecast": "X_WD_forecast"}
    return RenamedKeys(run, renamed, "load_run")


class TickEnvironment:
    """The environment as the daemon's ticks knew it: the core's MeasuredEnvironment given the
    logged states (`environments`: environment_t by seq) in the order the ticks took them, so
    that it derives the same third derivative from each state and the one before. Per
    proxy_state_t, start(m) before using the state of its first tick, finish(m) after."""

    def __init__(self, environments: dict):
        self.environments = environments
        self.measured = core.MeasuredEnvironment()
        self.kinds = {code: name for name, (code, _) in core.environment_kinds().items()}
        self.seq = None  # the state the last tick took

    def take(self, seq: int, t_env: float) -> bool:
        """The tick's state in effect (seq, its time on the run clock); False: not logged,
        or a state the daemon refused too."""
        env = self.environments.get(int(seq))
        if env is None or env.kind not in self.kinds:
            return False
        if seq != self.seq:
            try:
                taken = self.measured.set_state(
                    kind=self.kinds[env.kind],
                    t_env=float(t_env),
                    params=env.params,
                    dparams=env.dparams,
                    ddparams=env.ddparams,
                )
            except ValueError:
                taken = False
            if not taken:
                return False
            self.seq = seq
        return True

    def start(self, m) -> bool:
        return m.num_ticks > 0 and self.take(m.env_seq[0], m.t_env[0])

    def finish(self, m) -> None:
        for seq, t_env in zip(m.env_seq[1:], m.t_env[1:]):
            if seq >= 0:
                self.take(seq, t_env)

    @property
    def kind(self) -> str:
        return self.measured.kind


def true_errors(run: dict) -> dict:
    """e_p, e_r against the reference on the logged environment at each control tick (the
    state in effect, extrapolated to the tick as the daemon did: TickEnvironment), and that
    environment ("surface": its kind and parameters at the tick, or None)."""
    environment = TickEnvironment(run["environments"])
    e_p, e_r, X_WD, surface = [], [], [], []
    for k, m in enumerate(run["proxy_states"]):
        if environment.start(m):
            X_WT, t = run["X_WT"][k], float(run["t"][k])
            ref, _, _ = environment.measured.reference(X_WT, t)
            e_p.append(np.linalg.norm(X_WT[:3, 3] - ref[:3, 3]))
            e_r.append(np.linalg.norm(core.se3_log(core.se3_inv(ref) @ X_WT)[:3]))
            X_WD.append(ref)
            surface.append((environment.kind, environment.measured.params(t)))
        else:
            e_p.append(np.nan)
            e_r.append(np.nan)
            X_WD.append(np.full((4, 4), np.nan))
            surface.append(None)
        environment.finish(m)
    return {"e_p": np.array(e_p), "e_r": np.array(e_r), "X_WD": np.array(X_WD), "surface": surface}


def true_surface_errors(proxies: list, truth: list) -> np.ndarray:
    """[m] the signed distance ||p - c|| - r of each cycle's tool from the true sphere
    (environment_truth's states, linear between them) at the cycle's wall-clock utime; NaN
    outside the truth's span."""
    t = np.array([m.utime for m in truth], float)
    order = np.argsort(t)
    t, params = t[order], np.array([m.params for m in truth])[order]
    at = np.array([m.utime for m in proxies], float)
    sphere = np.stack(
        [np.interp(at, t, params[:, j], left=np.nan, right=np.nan) for j in range(4)], 1
    )
    p = np.array([m.p_WT for m in proxies])
    return np.linalg.norm(p - sphere[:, :3], axis=1) - sphere[:, 3]


def run_summary(run: dict, settle: float = 1.0, stall: float | None = None) -> dict:
    """TTE [m], RTE [rad], RFI, TFI over the control cycles that have been ARMED without a
    break for at least `settle` seconds (the metrics of simulate; a HOLD episode restarts the
    count), with the run's timing and safety figures. With `stall` [s], a cycle with a tick
    the real-time thread woke for later than that (a stall of the host, which the loop then
    catches up) restarts the count too: the metrics of the controller, not of the host; the
    ARMED cycles so marked are counted in `stalled_cycles`."""
    from .metrics import following_indices, rte, tte

    armed = run["safety"] == ARMED
    stalled = np.zeros(len(armed), bool) if stall is None else run["wake_max"] > stall
    since = np.full(len(armed), -np.inf)  # start of the current armed stretch
    start = None
    for k, a in enumerate(armed):
        a = a and not stalled[k]
        start = (run["t"][k] if start is None else start) if a else None
        since[k] = run["t"][k] - start if a else -np.inf
    keep = armed & (since >= settle) & np.isfinite(run["e_p"])
    out = {"cycles": len(run["t"]), "armed_cycles": int(armed.sum()), "samples": int(keep.sum())}
    out["stalled_cycles"] = int((stalled & armed).sum())
    if keep.any():
        rfi, tfi = following_indices(run["V_adm"][keep] + run["V_fb"][keep], run["F_T"][keep])
        out.update(TTE=tte(run["e_p"][keep]), RTE=rte(run["e_r"][keep]), RFI=rfi, TFI=tfi)
        if "e_true" in run:  # TTE against the true surface (an observed heart)
            e = run["e_true"][keep]
            out["TTE_true"] = tte(np.abs(e[np.isfinite(e)]))
    else:
        out.update(TTE=np.nan, RTE=np.nan, RFI=np.nan, TFI=np.nan)
    st = run["statuses"]
    if st:
        last = st[-1]
        out.update(
            overruns=int(last.overruns),
            hold_episodes=int(last.hold_episodes),
            wake_p50=float(np.median([s.wake_p50 for s in st])),
            wake_p99=float(np.max([s.wake_p99 for s in st])),
            run_id=int(last.run_id),
            final_safety=int(last.safety),
        )
    return out


def plot_daemon_run(run: dict, path: Path, title: str) -> Path:
    """Errors, manual wrench and safety state of a daemon run."""
    from .plot import pyplot, save_figure

    plt = pyplot()

    t = run["t"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    # log scales: the approach spans millimetres, the steady state microns
    axes[0].semilogy(t, run["e_p"] * 1e3, lw=0.8)
    axes[0].set_ylabel("e_p [mm]")
    ax = axes[0].twinx()
    ax.semilogy(t, run["e_r"], lw=0.6, color="C1")
    ax.set_ylabel("e_r [rad]", color="C1")
    for i, name in enumerate("xyz"):
        axes[1].plot(t, run["F_T"][:, 3 + i], lw=0.7, label=f"f_{name}")
    axes[1].set_ylabel("F_T force [N]")
    axes[1].legend(loc="upper right", fontsize=8)
    axes[2].step(t, run["safety"], where="post")
    axes[2].set_yticks(list(safety_names()), list(safety_names().values()))
    axes[2].set_xlabel("run time [s]")
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)
