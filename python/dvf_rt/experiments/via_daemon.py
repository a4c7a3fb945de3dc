"""An experiment's case over the full path: dvf-rtd with its LCM peers (the sphere's states at
500 Hz, the virtual Omni's joints at 1 kHz) through `dvf-rt up`, instead of the in-process
simulator. As root each case runs in a network namespace of its own, so parallel cases never
hear each other; otherwise the cases run one at a time on the default udpm group."""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from .. import netns
from ..codes import ARMED


def daemon_config(s, environment: str = "sphere") -> str:
    """The `dvf-rt up` configuration of Scenario `s`: controller, timing, estimator, proxy
    start and the peers (the sphere, or `environment` "heart": dvf-rt env's beating heart
    about the same centre and mean radius; the hand through the device). With a robot the
    sphere is placed under its tool, as the simulator places it."""
    from ..config import rpy_of

    def value(x) -> str:
        if isinstance(x, int) and not isinstance(x, bool):
            return str(x)
        if isinstance(x, str):
            return f'"{x}"'
        if isinstance(x, (tuple, list, np.ndarray)):
            return "[" + ", ".join(repr(float(v)) for v in x) + "]"
        return repr(x)

    g0 = s.initial_pose()
    tables = {
        "controller": dict(
            k_p=float(s.k_p),
            k_r=float(s.k_r),
            c_r=float(s.c_r),
            c_p=float(s.c_p),
            feedforward=s.feedforward,
            law=s.law,
            v_max=float(s.v_max),
            w_max=float(s.w_max),
            a_max=float(s.a_max),
            alpha_max=float(s.alpha_max),
            blend_time=float(s.blend_time),
        ),
        "timing": dict(
            haptic_rate=float(s.haptic_rate),
            control_rate=float(s.control_rate),
            transport_delay=float(s.transport_delay),
        ),
        "estimator": dict(mode=s.estimator),
        "proxy": dict(position=g0[:3, 3], rpy=rpy_of(g0[:3, :3])),
        "peers.env": dict(
            kind=environment,
            r0=float(s.r0),
            **({} if environment == "heart" else {"dr": float(s.dr), "w": float(s.w)}),
            center=s.sphere_center(),
            **({"rate": float(s.environment_rate)} if s.environment_rate > 0 else {}),
        ),
        "peers.device": dict(
            wrench=s.wrench,
            intensity=s.intensity,
            axis=s.axis,
            frequency=float(s.frequency),
            force=float(s.force),
            moment=float(s.moment_amplitude),
            seed=int(s.seed),
        ),
    }
    if s.robot != "none":  # its servo, and the forecast's model of it, as the scenario has them
        tables["peers.robot"] = dict(bandwidth=float(s.servo_bandwidth), delay=float(s.servo_delay))
        model = s.servo_model()
        tables["arm"] = dict(
            servo_bandwidth=model.bandwidth,
            servo_delay=model.delay,
            servo_filter_cutoff=model.filter_cutoff,
        )
    out = []
    for name, keys in tables.items():
        out.append(f"[{name}]")
        out += [f"{k} = {value(v)}" for k, v in keys.items()]
        out.append("")
    return "\n".join(out)


def run(s, environment: str = "sphere") -> tuple[dict, dict]:
    """(summary, run) of Scenario `s` through the daemon (with its robot: `dvf-rt up --robot
    kdl`; `environment` as daemon_config takes it): the metrics of run_summary after
    `s.settle` armed seconds, and the armed control cycles with t from the arming."""
    from ..runlog import load_run, run_summary

    with tempfile.TemporaryDirectory() as d, netns.maybe_namespace("dvf_exp") as prefix:
        config = Path(d) / "case.toml"
        config.write_text(daemon_config(s, environment))
        log = Path(d) / "case.lcm"
        cmd = [sys.executable, "-m", "dvf_rt.cli", "up", "--config", str(config), "--log"]
        cmd += [str(log), "--duration", str(s.duration), "--settle", str(s.settle)]
        if s.robot != "none":
            cmd += ["--robot", "kdl"]
        done = subprocess.run(prefix + cmd, capture_output=True, text=True, timeout=s.duration + 90)
        if done.returncode != 0:
            raise RuntimeError(
                f"dvf-rt up failed ({done.returncode}): {done.stdout[-600:]}{done.stderr[-600:]}"
            )
        r = load_run(log)
        summary = run_summary(r, settle=s.settle)
    armed = r["safety"] == ARMED
    t0 = r["t"][armed][0] if armed.any() else 0.0
    run = {key: r[key][armed] for key in ("e_p", "e_r", "F_T", "V_adm", "V_fb")}
    run["t"] = r["t"][armed] - t0
    return summary, run
