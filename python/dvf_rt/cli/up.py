"""dvf-rt up: the daemon and its peers (environment, device, logger) from one configuration.

Starts each as its own process talking over LCM, prefixes their output with their names, arms
the daemon once all are ready, and stops everything cleanly on Ctrl-C, after --duration, or as
soon as any process dies (saying which and why); if up itself is killed, its children stop by
themselves (dvf_rt/supervision.py). Ends with a summary from the log (the metrics of simulate)
and a PNG of the run, all in a folder of the run's own (nothing is overwritten without
--force). It starts nothing while another dvf-rtd is heard on its bus, and its summary and
exit code are about its own daemon's run only. Exit codes: 0 the run went through; 1 a process
failed, the daemon would not arm, or another daemon held it; 2 bad arguments or configuration,
or an existing file in the way; 3 LCM could not start; 5 another dvf-rtd is on the bus."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from ..affinity import keep_off_cpu
from ..channels import COMMAND_CHANNEL, STATUS_CHANNEL
from ..peers.logger import manifest_path
from ..supervision import child_environment
from ..tracking.imaging import MODALITIES
from .common import add_lcm_option, open_lcm

# [s] the daemon HOLDs when the console's enabling device has not been heard for this long; up
# holds it (ENABLE every 50 ms) from before the arm request until after the disarm.
ENABLE_TIMEOUT = 0.25
BUS_TAKEN = 5  # exit code: another dvf-rtd is on the bus
# [s] up listens this long for another daemon's heartbeat (20 Hz) before it starts anything
BUS_LISTEN = 0.6
# the first line dvf-rtd writes, once it runs (DISARMED): its run id
DAEMON_STARTED = re.compile(r"dvf-rtd: run (\d+) on .*; DISARMED;")
# what a daemon's status message says while it hears another dvf-rtd, which holds it
# (daemon/daemon_core.cpp): the other's run id
OTHER_DAEMON = re.compile(r"another dvf-rtd on this bus: run (\d+)")

# The options of dvf-rt env and dvf-rt device that up sets itself (the bus, the channel, the
# keys, the lifetime): not keys of their [peers.*] tables.
UP_SETS = {"lcm-url", "channel", "status-channel", "key-file", "daemon-key-file", "duration"}
# The peers' options that take [at, for] pairs, repeated: in a table, a list of pairs.
SPANS = ("pause", "block", "user-stop", "drop", "outlier-burst", "ecg-pause")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "up",
        help="start dvf-rtd with its peers, run, summarise",
        description=__doc__,
        formatter_class=Help,
    )
    p.add_argument(
        "--config",
        default=None,
        help="dvf-rtd's TOML file; its [peers.env], [peers.device], [peers.robot] and "
        "[peers.track] tables set the peers (keys: the options of dvf-rt env, dvf-rt device, "
        "dvf-rt robot and dvf-rt track)",
    )
    p.add_argument("--duration", type=float, default=10.0, help="armed run time [s]")
    p.add_argument(
        "--robot",
        default="none",
        choices=("none", "kdl"),
        help="kdl: the fixture acts on a simulated Panda's measured tool (dvf-rt robot, "
        "lockstep) instead of the proxy (docs/robot.md)",
    )
    p.add_argument(
        "--observe",
        default=None,
        choices=tuple(MODALITIES),
        help="the heart as it is really seen: dvf-rt env --kind heart --observe MODALITY "
        "publishes a modality's frames and the ECG of a true heart, and dvf-rt track turns them "
        "into the daemon's environment (docs/environment.md)",
    )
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
    p.add_argument(
        "-q",
        "--quiet",
        action="store_true",
        help="print only up's own lines and the summary, not each process's output (a "
        "process that dies is still named with its last line)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="one dvf-rtd configuration key in TOML syntax, as dvf-rtd --set takes it, e.g. "
        "controller.k_p=20 (repeatable; over --config and what up sets; checked before the run)",
    )
    add_lcm_option(p)
    p.set_defaults(func=run)


class Help(argparse.RawDescriptionHelpFormatter):
    """up --help: the module's text as written, and each option's default where its help does
    not say it already."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if default in (None, False, [], argparse.SUPPRESS) or "default" in text.lower():
            return text
        return f"{text} (default: {default})"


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


PEERS = ("env", "device", "robot", "track")  # the [peers.*] tables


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
    for peer in data.get("peers", {}):
        if peer not in PEERS:
            raise ValueError(
                f"{path}:peers.{peer}: unknown peer; expected one of {', '.join(PEERS)}"
            )
    return data


def daemons_heard(url: str, channel: str, seconds: float):
    """status.Heard: every dvf-rtd heard on `channel` within `seconds`, signed or not: another
    deployment's daemon counts too (two controllers must never share a bus)."""
    from .status import Heard

    lc = open_lcm(url, "dvf-rt up")
    heard = Heard()
    sub = lc.subscribe(channel, lambda _channel, data: heard.take(data))
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        lc.handle_timeout(max(1, int(left * 1e3)))
    lc.unsubscribe(sub)
    return heard


def peer_parser(peer: str) -> argparse.ArgumentParser:
    """dvf-rt env's or dvf-rt device's own parser."""
    from . import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[peer]


def peer_settings(path: str | None, peer: str, table: dict) -> argparse.Namespace:
    """The options `table` ([peers.PEER]) gives the peer, read by the peer's own parser and
    checked by its own checks before any process starts: ValueError naming the key as written
    (file:peers.env.w = "fast") and what is expected."""
    from . import suggest
    from .common import in_user_terms
    from .device import profile_from as device_profile
    from .env import profile_from as env_profile

    parser = peer_parser(peer)
    keys = sorted(
        o[2:]
        for a in parser._actions
        for o in a.option_strings
        if o.startswith("--") and o[2:] not in UP_SETS | {"help"}
    )
    where = f"{path}:peers.{peer}"
    for key in table:
        if key not in keys:
            raise ValueError(
                f"{where}.{key}: unknown key; expected one of {', '.join(keys)}{suggest(key, keys)}"
            )
    typed = {k.replace("-", "_"): f"{where}.{k} = {json.dumps(v)}" for k, v in table.items()}
    for key in SPANS:
        spans = table.get(key, [])
        if not (
            isinstance(spans, list) and all(isinstance(p, list) and len(p) == 2 for p in spans)
        ):
            said = typed[key.replace("-", "_")]
            raise ValueError(f"{said}: expected a list of [at, for] pairs [s]")

    def refuse(message: str):  # the parser's error, said of the key
        m = re.match(r"argument --([\w-]+)[^:]*: (.*)", message)
        dest = m.group(1).replace("-", "_") if m else None
        raise ValueError(f"{typed[dest]}: {m.group(2)}" if dest in typed else f"{where}: {message}")

    parser.error = refuse
    args = parser.parse_args(peer_args(table))
    if peer in ("robot", "track"):  # their options are checked when they start
        return args
    try:
        (env_profile if peer == "env" else device_profile)(args)
    except ValueError as err:
        said = in_user_terms(str(err), typed)
        raise ValueError(said if said != str(err) else f"{where}: {err}") from None
    return args


def option_value(value) -> str:
    """A value as an option's argument: a float in plain decimals, exactly (argparse takes
    "-2.7e-16" for an option, not a number)."""
    if isinstance(value, float) and "e" in repr(value):
        from decimal import Decimal

        return format(Decimal(repr(value)), "f")
    return str(value)


def peer_args(table: dict) -> list[str]:
    out = []
    for key, value in table.items():
        if key in SPANS:  # a list of [at, for] pairs: the option repeated
            for at, length in value:
                out += ["--" + key, str(at), str(length)]
            continue
        out.append("--" + key)
        if isinstance(value, list):
            out.extend(option_value(v) for v in value)
        else:
            out.append(option_value(value))
    return out


class Process:
    """A child whose output lines are printed with its name in front."""

    def __init__(self, name: str, cmd: list[str], echo: bool = True):
        self.name, self.echo = name, echo
        self.ready = threading.Event()
        self.run_id: int | None = None  # a daemon's, from its first line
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
            started = DAEMON_STARTED.match(line)
            if started:
                self.run_id = int(started.group(1))
            if line.endswith(": ready") or started:
                self.ready.set()
            if self.echo:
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
        tables = config.setdefault("peers", {})
        if args.observe:  # the heart, seen
            tables["env"] = {**tables.get("env", {}), "kind": "heart", "observe": args.observe}
        env, _, _, _ = (peer_settings(args.config, p, tables.get(p, {})) for p in PEERS)
        if tables.get("robot") and args.robot == "none":
            raise ValueError(f"{args.config}:peers.robot: set, but no --robot to run it")
        if tables.get("track") and not env.observe:
            raise ValueError(
                f"{args.config}:peers.track: set, but nothing is observed (--observe, or "
                "observe in [peers.env])"
            )
    except ValueError as err:
        print(f"dvf-rt up: {err}", file=sys.stderr)
        return 2
    if not (args.duration > 0 and math.isfinite(args.duration)):
        print(f"dvf-rt up: --duration {args.duration}: expected a time > 0 [s]", file=sys.stderr)
        return 2
    url = config.get("lcm", {}).get("url", args.lcm_url)
    channels = {"command": COMMAND_CHANNEL, "status": STATUS_CHANNEL, **config.get("channels", {})}
    others = daemons_heard(url, channels["status"], BUS_LISTEN)
    if others.newest:
        from .status import describe

        heard = "; ".join(describe(others.record(i))[0] for i in sorted(others.newest))
        print(
            f"dvf-rt up: another dvf-rtd is on {url}: {heard}."
            " Two controllers must not share a bus: stop it, or give this run a bus of its own"
            " (--lcm-url, or [lcm] url in --config)",
            file=sys.stderr,
        )
        return BUS_TAKEN
    log = Path(args.log) if args.log else run_folder(Path(args.out)) / "run.lcm"
    png = Path(args.png) if args.png else log.with_suffix(".png")
    written = (log, manifest_path(log), log.with_suffix(".daemon.toml"), png)
    taken = [p for p in written if p.exists()]
    if taken and not args.force:
        print(f"dvf-rt up: {taken[0]} exists; pass --force to overwrite it", file=sys.stderr)
        return 2

    try:
        with run_keys(config) as keys:
            return launch(args, config, url, channels, env, log, png, keys)
    finally:  # a run folder of its own that nothing was written to is not left behind
        if not args.log and not any(log.parent.iterdir()):
            log.parent.rmdir()


def launch(args, config, url, channels, env, log, png, keys) -> int:
    """Starts the daemon and its peers (each peer given its role's key and the daemon's, when
    `keys` names the folder), arms, runs, stops them, summarises."""
    from ..config import Scenario, rpy_of
    from ..lcm_io import tool_path
    from ..peers.requests import EnablingDevice, request

    # The proxy starts as in simulate: 2 mm above the sphere, tilted off the normal; an arm's
    # tool starts where it is, the sphere placed under it as simulate places it.
    robot = args.robot != "none"
    sc = Scenario(r0=env.r0, dr=env.dr, w=env.w, robot="panda" if robot else "none")
    g0 = sc.initial_pose()
    daemon_cmd = [str(tool_path("dvf-rtd")), "--lcm-url", url]
    env_center = []
    if robot:
        daemon_cmd += arm_settings() + servo_settings(config)
        timing = config.get("timing", {})
        if "control_rate" not in timing:  # the law at the joints' rate, the haptic rate
            from .. import core

            rate = float(timing.get("haptic_rate", core.RtCycle.DEFAULTS["haptic_rate"]))
            daemon_cmd += ["--set", f"timing.control_rate={rate!r}"]
        if "center" not in config.get("peers", {}).get("env", {}):
            env_center = ["--center", *(option_value(float(x)) for x in sc.sphere_center())]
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
    daemon_cmd += [word for kv in args.set for word in ("--set", kv)]  # the last word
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

    tables = config.get("peers", {})
    observed = env.observe is not None  # the environment is the tracker's, from the images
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
        + peer_args(tables.get("env", {}))
        + env_center
        + (["--channel", channel_flag["env"]] if channel_flag["env"] and not observed else []),
        "device": me
        + ["device", "--lcm-url", url, "--status-channel", channels["status"]]
        + key_flags("device")
        + peer_args(config.get("peers", {}).get("device", {}))
        + (["--channel", channel_flag["device"]] if channel_flag["device"] else []),
    }
    if observed:  # after its imaging peer, before the device: up arms once it trusts its forecast
        track = (
            me
            + ["track", "--lcm-url", url, "--status-channel", channels["status"]]
            + key_flags("environment")
            + peer_args(tables.get("track", {}))
            + (["--channel", channel_flag["env"]] if channel_flag["env"] else [])
        )
        if robot and "jerk-limit" not in tables.get("track", {}):
            from ..tracking.tracker import ARM_JERK_LIMIT

            track += ["--jerk-limit", option_value(ARM_JERK_LIMIT)]
        peers = {
            **{k: v for k, v in peers.items() if k != "device"},
            "track": track,
            "device": peers["device"],
        }
    if robot:
        peers["robot"] = (
            me
            + ["robot", "--engine", args.robot, "--lcm-url", url]
            + ["--status-channel", channels["status"]]
            + key_flags("device")
            + peer_args(config.get("peers", {}).get("robot", {}))
            + (["--channel", channels["arm_status"]] if "arm_status" in channels else [])
            + (["--command-channel", channels["arm_command"]] if "arm_command" in channels else [])
        )
    interrupted = []
    signal.signal(signal.SIGINT, lambda *_: interrupted.append("Ctrl-C"))
    signal.signal(signal.SIGTERM, lambda *_: interrupted.append("SIGTERM"))
    procs: dict[str, Process] = {}
    failure = None
    console = argparse.Namespace(key_file=key_file("console"), daemon_key_file=key_file("daemon"))
    lc = open_lcm(url, "dvf-rt up", console, "console", channels["status"])
    enabling, run_id = None, None  # the daemon's run, once it runs
    try:
        # One after the other, each once the one before is ready: the logger first, so the log
        # holds every input the daemon uses (a replay needs them all).
        for name, cmd in peers.items():
            procs[name] = p = Process(name, cmd, echo=not args.quiet)
            deadline = time.monotonic() + 30.0
            while not p.ready.wait(0.05):
                failure = p.died() or (
                    f"{name} not ready within 30 s" if time.monotonic() > deadline else None
                )
                if failure or interrupted:
                    break
            if failure or interrupted:
                break
        run_id = procs["dvf-rtd"].run_id if "dvf-rtd" in procs else None
        if not failure and not interrupted:
            # every request names this run: another daemon's answer is not this one's
            enabling = EnablingDevice(
                lc, channels["command"], run_id=run_id, requester="dvf-rt up"
            ).hold()  # until after the disarm
            time.sleep(0.3)  # the estimator's window and the first environment states
            done, said, _ = request(
                lc,
                "arm",
                channels["command"],
                channels["status"],
                timeout=5.0,
                run_id=run_id,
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
                run_id=run_id or 0,
                requester="dvf-rt up",
            )
        if enabling is not None:
            enabling.release()
        codes = {}
        for name in ("dvf-rtd", "robot", "device", "track", "env", "log"):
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
    if not log.exists() or run_id is None:
        return 1
    return summarise(log, png, args.settle, failure is None, run_id)


def arm_settings() -> list[str]:
    """dvf-rtd's --set flags for the shipped Panda with an instrument on its hand, at its
    ready pose (dvf_rt.arm: the URDF, the maker's limits, the tool)."""
    from ..arm import INSTRUMENT_X_ET, PANDA_URDF, panda_limits, panda_ready
    from ..config import rpy_of

    limits = panda_limits()

    def array(values) -> str:
        return "[" + ", ".join(repr(float(x)) for x in values) + "]"

    sets = {
        "arm.urdf": json.dumps(str(PANDA_URDF)),
        "arm.base": json.dumps(limits["base"]),
        "arm.tool": json.dumps(limits["tool"]),
        "arm.tool_rpy": array(rpy_of(INSTRUMENT_X_ET[:3, :3])),
        "arm.tool_xyz": array(INSTRUMENT_X_ET[:3, 3]),
        "arm.acceleration": array(limits["acceleration"]),
        "arm.jerk": array(limits["jerk"]),
        "arm.q0": array(panda_ready()),
    }
    return [word for key, value in sets.items() for word in ("--set", f"{key}={value}")]


def servo_settings(config: dict) -> list[str]:
    """dvf-rtd's --set flags for its forecast's model of the simulated arm's servo: the
    figures dvf-rt robot runs it with ([peers.robot], or its defaults), for those the file's
    [arm] does not give."""
    from .. import core

    robot = config.get("peers", {}).get("robot", {})  # dvf-rt robot's options
    given = config.get("arm", {})
    sets = {
        f"arm.servo_{name}": float(robot.get(name.replace("_", "-"), core.ArmServo.DEFAULTS[name]))
        for name in ("bandwidth", "delay", "filter_cutoff")
        if f"servo_{name}" not in given
    }
    return [word for key, value in sets.items() for word in ("--set", f"{key}={value!r}")]


def channels_all(channels: dict) -> list[str]:
    """Every stream's channel: the file's [channels] over the defaults."""
    from ..channels import DEFAULTS

    return list({**DEFAULTS, **channels}.values())


def summarise(log: Path, png: Path, settle: float, ok: bool, run_id: int) -> int:
    """The metrics of this run (`run_id`: another daemon's messages in the log are not its);
    1 unless it went through (`ok`) with finite metrics and no other daemon held it."""
    from ..plot import angle_label, length_label
    from ..runlog import load_run, plot_daemon_run, run_summary

    try:
        run = load_run(log, run_id)
    except ValueError as err:
        print(f"dvf-rt up: {err}", file=sys.stderr)
        return 1
    others = sorted({int(m) for s in run["statuses"] for m in OTHER_DAEMON.findall(s.message)})
    if others:
        print(
            f"dvf-rt up: run {run_id} shared its bus with another dvf-rtd (run "
            f"{', '.join(map(str, others))}), which held it: the run did not go through",
            file=sys.stderr,
        )
        ok = False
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
    if "TTE_true" in s:
        tte = s["TTE_true"] * 1e3
        print(f"  against the true surface (the imaging peer's heart): TTE {tte:.4f} mm")
    if "overruns" in s:
        print(
            f"  overruns {s['overruns']}   HOLD episodes {s['hold_episodes']}   wake-up "
            f"latency p50 {s['wake_p50'] * 1e6:.0f} us, p99 {s['wake_p99'] * 1e6:.0f} us"
        )
    title = f"dvf-rt up: TTE {length_label(s['TTE'])}, RTE {angle_label(s['RTE'])}"
    try:
        print(f"  wrote {plot_daemon_run(run, png, title)}")
    except ImportError:
        print("  no PNG: matplotlib is not installed (pip install 'dvf-rt[plot]')")
    finite = math.isfinite(s["TTE"]) and math.isfinite(s["RTE"])
    return 0 if ok and finite else 1
