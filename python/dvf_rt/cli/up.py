"""dvf-rt up: the daemon and its peers (environment, device, logger) from one configuration.

Starts each as its own process talking over LCM, prefixes their output with their names, arms
the daemon once all are ready, and stops everything cleanly on Ctrl-C, after --duration, or as
soon as any process dies (saying which and why); if up itself is killed, its children stop by
themselves (dvf_rt/supervision.py). Ends with a summary from the log (the metrics of simulate)
and a PNG of the run, all in a folder of the run's own (nothing is overwritten without
--force). Exit codes: 0 the run went through; 1 a process failed or the daemon would not arm;
2 bad arguments or configuration, or an existing file in the way."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from ..affinity import keep_off_cpu
from ..peers.logger import manifest_path
from ..supervision import child_environment
from .common import add_lcm_option, open_lcm

# [s] the daemon HOLDs when the console's enabling device has not been heard for this long; up
# holds it (ENABLE every 50 ms) from before the arm request until after the disarm.
ENABLE_TIMEOUT = 0.25
PEER_KEYS = {
    "env": {"kind", "r0", "dr", "w", "rate", "center", "point", "normal", "pause"},
    "device": {
        "wrench",
        "intensity",
        "axis",
        "frequency",
        "force",
        "moment",
        "seed",
        "rate",
        "pause",
    },
}


def add_parser(sub) -> None:
    p = sub.add_parser("up", help="start dvf-rtd with its peers, run, summarise")
    p.add_argument(
        "--config",
        default=None,
        help="dvf-rtd's TOML file; its [peers.env] and [peers.device] tables set the "
        "peers (keys: the options of dvf-rt env and dvf-rt device)",
    )
    p.add_argument("--duration", type=float, default=10.0, help="armed run time [s]")
    p.add_argument(
        "--log",
        default=None,
        help="the run's LCM log (default: OUT/up-<date>-<time>/run.lcm, a folder of its own)",
    )
    p.add_argument("--out", default="out", help="where each run's folder goes")
    p.add_argument("--png", default=None, help="the run's plot (default: LOG with .png)")
    p.add_argument(
        "--force", action="store_true", help="overwrite an existing --log, its manifest and plot"
    )
    p.add_argument("--settle", type=float, default=1.0, help="left out of the metrics [s]")
    add_lcm_option(p)
    p.set_defaults(func=run)


@contextlib.contextmanager
def run_keys(config: dict):
    """The folder of the run's keys: the file's security.keys ("" gives None: an open bus), else
    fresh keys for this run only, in $XDG_RUNTIME_DIR (or a 0700 temporary folder; never beside
    the log), deleted when the run ends."""
    from ..security import deployment_keys

    security = config.get("security", {})
    if "keys" in security:
        yield security["keys"] or None
        return
    runtime = os.environ.get("XDG_RUNTIME_DIR")
    folder = tempfile.mkdtemp(
        prefix="dvf-keys-", dir=runtime if runtime and os.path.isdir(runtime) else None
    )
    try:
        deployment_keys(folder)
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def run_folder(root: Path) -> Path:
    """A new folder for one run, `root/up-<date>-<time>` (-2, -3, ... within the same second):
    a run never writes over another's log, manifest, configuration or plot."""
    stamp = time.strftime("up-%Y%m%d-%H%M%S")
    for n in range(1, 1000):
        folder = root / (stamp if n == 1 else f"{stamp}-{n}")
        try:
            folder.mkdir(parents=True)
            return folder
        except FileExistsError:
            continue
    raise ValueError(f"{root}: no free run folder for {stamp}")


def read_config(path: str | None) -> dict:
    if path is None:
        return {}
    try:
        import tomllib
    except ModuleNotFoundError:  # Python < 3.11
        import tomli as tomllib
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as err:
        raise ValueError(f"{path}: {err}") from err
    for peer, table in data.get("peers", {}).items():
        if peer not in PEER_KEYS:
            raise ValueError(f"{path}:peers.{peer}: unknown peer; expected env or device")
        for key in table:
            if key not in PEER_KEYS[peer]:
                raise ValueError(
                    f"{path}:peers.{peer}.{key}: unknown key; expected one of "
                    f"{', '.join(sorted(PEER_KEYS[peer]))}"
                )
    return data


def peer_args(table: dict) -> list[str]:
    out = []
    for key, value in table.items():
        if key == "pause":  # a list of [at, for] pairs
            for at, length in value:
                out += ["--pause", str(at), str(length)]
            continue
        out.append("--" + key)
        out.extend(str(v) for v in value) if isinstance(value, list) else out.append(str(value))
    return out


class Process:
    """A child whose output lines are printed with its name in front."""

    def __init__(self, name: str, cmd: list[str]):
        self.name = name
        self.ready = threading.Event()
        self.lines: list[str] = []
        self.proc = subprocess.Popen(
            cmd,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            bufsize=1,
            env=child_environment(),  # it stops when up dies, however up dies
        )
        self.thread = threading.Thread(target=self._pump, daemon=True)
        self.thread.start()

    def _pump(self) -> None:
        for line in self.proc.stdout:
            line = line.rstrip("\n")
            self.lines.append(line)
            if line.endswith(": ready") or " DISARMED" in line:
                self.ready.set()
            print(f"[{self.name:6s}] {line}", flush=True)

    def died(self) -> str | None:
        code = self.proc.poll()
        if code is None:
            return None
        why = f"signal {-code}" if code < 0 else f"exit code {code}"
        last = self.lines[-1] if self.lines else "(no output)"
        return f"{self.name} died ({why}): {last}"

    def stop(self, timeout: float = 3.0) -> int | None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.thread.join(1.0)
        return self.proc.returncode


def run(args: argparse.Namespace) -> int:
    try:
        config = read_config(args.config)
    except ValueError as err:
        print(f"dvf-rt up: {err}", file=sys.stderr)
        return 2
    if not (args.duration > 0 and math.isfinite(args.duration)):
        print(f"dvf-rt up: --duration {args.duration}: expected a time > 0 [s]", file=sys.stderr)
        return 2
    url = config.get("lcm", {}).get("url", args.lcm_url)
    channels = {"command": "DVF_COMMAND", "status": "DVF_STATUS", **config.get("channels", {})}
    env = {
        "kind": "sphere",
        "r0": 0.015,
        "dr": 0.005,
        "w": 5.0,
        "rate": 500.0,
        **config.get("peers", {}).get("env", {}),
    }
    device = {"wrench": "sinusoid", **config.get("peers", {}).get("device", {})}
    log = Path(args.log) if args.log else run_folder(Path(args.out)) / "run.lcm"
    png = Path(args.png) if args.png else log.with_suffix(".png")
    written = (log, manifest_path(log), log.with_suffix(".daemon.toml"), png)
    taken = [p for p in written if p.exists()]
    if taken and not args.force:
        print(f"dvf-rt up: {taken[0]} exists; pass --force to overwrite it", file=sys.stderr)
        return 2

    with run_keys(config) as keys:
        return launch(args, config, url, channels, env, device, log, png, keys)


def launch(args, config, url, channels, env, device, log, png, keys) -> int:
    """Starts the daemon and its peers (each peer given its role's key and the daemon's, when
    `keys` names the folder), arms, runs, stops them, summarises."""
    from ..config import Scenario, rpy_of
    from ..lcm_io import tool_path
    from ..peers.requests import EnablingDevice, request

    # The proxy starts as in simulate: 2 mm above the sphere, tilted off the normal.
    sc = Scenario(r0=float(env["r0"]), dr=float(env["dr"]), w=float(env["w"]))
    g0 = sc.initial_pose()
    daemon_cmd = [str(tool_path("dvf-rtd")), "--lcm-url", url]
    if "proxy" not in config:  # unless the file places it
        position = ", ".join(repr(float(x)) for x in g0[:3, 3])
        rpy = ", ".join(repr(x) for x in rpy_of(g0[:3, :3]))
        daemon_cmd += ["--set", f"proxy.position=[{position}]", "--set", f"proxy.rpy=[{rpy}]"]
    if keys is not None and "keys" not in config.get("security", {}):
        daemon_cmd += ["--set", f"security.keys={json.dumps(keys)}"]
    if "enable_timeout" not in config.get("safety", {}):  # the console's enabling device
        daemon_cmd += ["--set", f"safety.enable_timeout={ENABLE_TIMEOUT!r}"]
    if "clocks" not in config:  # unless the file says: the peers up starts share this host's
        # wall clock, so their stamps map exactly (no transport delay taken for freshness)
        daemon_cmd += ["--set", 'clocks.joint_state="wall"', "--set", 'clocks.environment="wall"']
    if args.config:
        daemon_cmd += ["--config", args.config]
    # The daemon's effective configuration, exact, goes into the log's manifest: a replay
    # rebuilds the very same cycle from it.
    effective = log.with_suffix(".daemon.toml")
    effective.parent.mkdir(parents=True, exist_ok=True)
    printed = subprocess.run(daemon_cmd + ["--print-config"], capture_output=True, text=True)
    if printed.returncode != 0:
        print(f"dvf-rt up: {printed.stderr.strip()}", file=sys.stderr)
        return 2
    effective.write_text(printed.stdout)
    # A real-time thread pinned by realtime.cpu has its CPU to itself: this supervisor and the
    # peers it starts (they inherit the mask) run on the others, as the daemon's LCM threads do.
    keep_off_cpu(read_config(str(effective)).get("realtime", {}).get("cpu", -1))
    me = [sys.executable, "-m", "dvf_rt.cli"]
    channel_flag = {"env": channels.get("environment"), "device": channels.get("joint_state")}

    def key_file(role: str) -> str | None:  # a role's key of this run, none on an open bus
        return str(Path(keys) / f"{role}.key") if keys else None

    def key_flags(role: str | None) -> list[str]:  # a peer's own key and the daemon's
        if keys is None:
            return []
        own = ["--key-file", key_file(role)] if role else []
        return own + ["--daemon-key-file", key_file("daemon")]

    peers = {
        "log": me
        + ["log", str(log), "--lcm-url", url, "--config", str(effective)]
        + (["--force"] if args.force else [])
        + ["--status-channel", channels["status"]]
        + key_flags(None)
        + (["--channels", *channels_all(channels)] if config.get("channels") else []),
        "dvf-rtd": daemon_cmd,
        "env": me
        + ["env", "--lcm-url", url, "--status-channel", channels["status"]]
        + key_flags("environment")
        + peer_args(env)
        + (["--channel", channel_flag["env"]] if channel_flag["env"] else []),
        "device": me
        + ["device", "--lcm-url", url, "--status-channel", channels["status"]]
        + key_flags("device")
        + peer_args(device)
        + (["--channel", channel_flag["device"]] if channel_flag["device"] else []),
    }
    interrupted = []
    signal.signal(signal.SIGINT, lambda *_: interrupted.append("Ctrl-C"))
    signal.signal(signal.SIGTERM, lambda *_: interrupted.append("SIGTERM"))
    procs: dict[str, Process] = {}
    failure = None
    console = argparse.Namespace(key_file=key_file("console"), daemon_key_file=key_file("daemon"))
    lc = open_lcm(url, "dvf-rt up", console, "console", channels["status"])
    enabling = EnablingDevice(lc, channels["command"], requester="dvf-rt up")
    try:
        # One after the other, each once the one before is ready: the logger first, so the log
        # holds every input the daemon uses (a replay needs them all).
        for name, cmd in peers.items():
            procs[name] = p = Process(name, cmd)
            deadline = time.monotonic() + 30.0
            while not p.ready.wait(0.05):
                failure = p.died() or (
                    f"{name} not ready within 30 s" if time.monotonic() > deadline else None
                )
                if failure or interrupted:
                    break
            if failure or interrupted:
                break
        if not failure and not interrupted:
            enabling.hold()  # until after the disarm
            time.sleep(0.3)  # the estimator's window and the first environment states
            done, said, _ = request(
                lc,
                "arm",
                channels["command"],
                channels["status"],
                timeout=5.0,
                requester="dvf-rt up",
            )
            print(f"[up    ] arm: {said}", flush=True)
            if not done:
                failure = f"the daemon did not arm: {said}"
        end = time.monotonic() + args.duration
        while not failure and not interrupted and time.monotonic() < end:
            time.sleep(0.02)
            failure = next((d for d in (p.died() for p in procs.values()) if d), None)
            if failure:  # said at once; stopping the others takes a moment
                print(f"[up    ] {failure}; stopping the others", flush=True)
    finally:
        if not failure:
            request(
                lc,
                "disarm",
                channels["command"],
                channels["status"],
                timeout=1.0,
                requester="dvf-rt up",
            )
        enabling.release()
        codes = {}
        for name in ("dvf-rtd", "device", "env", "log"):
            if name in procs:
                codes[name] = procs[name].stop()
    if interrupted:
        print(f"[up    ] stopped by {interrupted[0]}", flush=True)
    if failure:
        print(f"dvf-rt up: {failure}", file=sys.stderr)
    bad = {n: c for n, c in codes.items() if c not in (0, None)}
    if bad and not failure:
        failure = f"exit codes {bad}"
        print(f"dvf-rt up: {failure}", file=sys.stderr)
    if not log.exists():
        return 1
    return summarise(log, png, args.settle, failure is None)


def channels_all(channels: dict) -> list[str]:
    from ..peers.logger import DVF_CHANNELS

    names = dict(
        zip(
            ("joint_state", "environment", "config", "command", "proxy_state", "status"),
            DVF_CHANNELS,
        )
    )
    names.update(channels)
    return list(names.values())


def summarise(log: Path, png: Path, settle: float, ok: bool) -> int:
    from ..runlog import load_run, plot_daemon_run, run_summary

    try:
        run = load_run(log)
    except ValueError as err:
        print(f"dvf-rt up: {err}", file=sys.stderr)
        return 1
    s = run_summary(run, settle=settle)
    armed_s = s["armed_cycles"] / max(1, s["cycles"]) * (run["t"][-1] - run["t"][0])
    print(
        f"summary: run {s.get('run_id', '?')}, {run['t'][-1]:.1f} s, armed {armed_s:.1f} s, "
        f"{s['samples']} control cycles measured (after {settle:g} s armed)"
    )
    print(
        f"  TTE {s['TTE'] * 1e3:.4f} mm   RTE {s['RTE']:.5f} rad   RFI {s['RFI']:.4f}   "
        f"TFI {s['TFI']:.4f}"
    )
    if "overruns" in s:
        print(
            f"  overruns {s['overruns']}   HOLD episodes {s['hold_episodes']}   wake-up "
            f"latency p50 {s['wake_p50'] * 1e6:.0f} us, p99 {s['wake_p99'] * 1e6:.0f} us"
        )
    title = f"dvf-rt up: TTE {s['TTE'] * 1e3:.3f} mm, RTE {s['RTE']:.4f} rad"
    try:
        print(f"  wrote {plot_daemon_run(run, png, title)}")
    except ImportError:
        print("  no PNG: matplotlib is not installed (pip install 'dvf-rt[plot]')")
    finite = math.isfinite(s["TTE"]) and math.isfinite(s["RTE"])
    return 0 if ok and finite else 1
