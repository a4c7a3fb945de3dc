"""Shared fixtures and strategies. Hypothesis runs derandomized: every run is the same."""

import contextlib
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.linalg import logm

from dvf_rt import netns as netns_module
from dvf_rt.bench.system import program
from dvf_rt.channels import STATUS_CHANNEL

settings.register_profile(
    "dvf",
    derandomize=True,
    max_examples=200,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("dvf")

finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


def unit_vectors():
    """Unit 3-vectors, uniformly enough for property tests."""
    return (
        arrays(np.float64, 3, elements=finite)
        .filter(lambda v: np.linalg.norm(v) > 0.1)
        .map(lambda v: v / np.linalg.norm(v))
    )


def rotation_vectors(max_angle=np.pi - 1e-3, min_angle=0.0):
    """psi = angle * axis with angle in [min_angle, max_angle]."""
    return st.tuples(unit_vectors(), st.floats(min_angle, max_angle)).map(lambda t: t[0] * t[1])


def twists(max_angle=np.pi - 1e-3, scale=1.0):
    """6-vectors (psi, q) with |psi| <= max_angle and |q_i| <= scale."""
    return st.tuples(rotation_vectors(max_angle), arrays(np.float64, 3, elements=finite)).map(
        lambda t: np.concatenate([t[0], scale * t[1]])
    )


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


def logged_environment_at(run: dict, m) -> np.ndarray:
    """The parameters of the environment state a proxy_state_t's control tick used, extrapolated
    to that tick as docs/math.md says, computed here, not by the core: p + p' h + p'' h^2 / 2
    + j h^3 / 6, h = t - t_env, j the change of p'' since the state in effect the tick before
    this one was taken (same kind), over their t_env apart, if that is at most JERK_SPAN."""
    from dvf_rt import core

    if "_env_before" not in run:  # each state's predecessor (seq, t_env), in tick order
        before, last = {}, None
        for p in run["proxy_states"]:
            for seq, t_env in zip(p.env_seq, p.t_env):
                if seq >= 0 and (last is None or seq != last[0]):
                    before.setdefault(seq, last)
                    last = (seq, t_env)
        run["_env_before"] = before
    env = run["environments"][m.env_seq[0]]
    h = m.t - m.t_env[0]
    jerk = np.zeros(len(env.params))
    prev = run["_env_before"].get(m.env_seq[0])
    if prev is not None and prev[0] in run["environments"]:
        e0, apart = run["environments"][prev[0]], m.t_env[0] - prev[1]
        if e0.kind == env.kind and 0 < apart <= core.MeasuredEnvironment.JERK_SPAN:
            jerk = (np.array(env.ddparams) - np.array(e0.ddparams)) / apart
    taylor = (np.array(env.dparams), 0.5 * np.array(env.ddparams), jerk / 6)
    return np.array(env.params) + sum(c * h ** (k + 1) for k, c in enumerate(taylor))


@contextlib.contextmanager
def network_namespace():
    """A command prefix running inside a fresh network namespace with multicast routed on lo:
    the test's LCM traffic stays on this machine and meets no other test's."""
    if not netns_module.available():
        pytest.skip("network namespaces need root and iproute2 (CI runs as root)")
    with netns_module.network_namespace() as prefix:
        yield prefix


@contextlib.contextmanager
def two_hosts():
    """Two network namespaces joined by a veth pair (10.77.0.1 and .2), multicast routed over
    it: udpm with ttl=1 between them is LCM between two hosts on one link. Yields the two
    command prefixes."""
    if not netns_module.available():
        pytest.skip("network namespaces need root and iproute2 (CI runs as root)")
    tag = uuid.uuid4().hex[:8]
    names = [f"dvf_host{i}_{tag}" for i in (1, 2)]
    links = [f"dvfa{tag[:6]}", f"dvfb{tag[:6]}"]
    try:
        for n in names:
            subprocess.run(["ip", "netns", "add", n], check=True)
        subprocess.run(
            ["ip", "link", "add", links[0], "netns", names[0], "type", "veth", "peer", "name"]
            + [links[1], "netns", names[1]],
            check=True,
        )
        prefixes = [["ip", "netns", "exec", n] for n in names]
        for k, (prefix, link) in enumerate(zip(prefixes, links)):
            for cmd in (
                ["ip", "link", "set", "lo", "up"],
                ["ip", "addr", "add", f"10.77.0.{k + 1}/24", "dev", link],
                ["ip", "link", "set", link, "up"],
                ["ip", "route", "add", "224.0.0.0/4", "dev", link],
            ):
                subprocess.run(prefix + cmd, check=True)
        yield prefixes
    finally:
        for n in names:
            netns_module.end_processes(n)
            subprocess.run(["ip", "netns", "del", n], check=False)


@pytest.fixture
def netns():
    with network_namespace() as prefix:
        yield prefix


@pytest.fixture(scope="module")
def module_netns():
    with network_namespace() as prefix:
        yield prefix


def vee4(M):
    """(omega, v) of a 4x4 twist matrix [[omega^, v], [0, 0]]."""
    return np.r_[M[2, 1], M[0, 2], M[1, 0], M[:3, 3]]


def fd_spatial(f, x, h):
    """(d/dx f) f^-1 by a central difference of the matrix logarithm (second order)."""
    return vee4(np.real(logm(f(x + h) @ np.linalg.inv(f(x - h))))) / (2 * h)


def pytest_addoption(parser):
    parser.addoption(
        "--full-counts",
        action="store_true",
        help="the reliability suite's full counts (1e6 junk messages, 20 kills, ...) instead "
        "of the fast default",
    )


@pytest.fixture(scope="session")
def full_counts(request) -> bool:
    return request.config.getoption("--full-counts")


URL = "udpm://239.255.76.67:7667?ttl=0"
# [s] a tick woken this late: the host stalled the loop (this VM's stalls last 60-130 ms),
# well above a loaded 2-core machine's scheduling latency (up to ~10 ms measured for a
# daemon on SCHED_OTHER during the full suite), which is the loop's own to absorb
HOST_STALL = 30e-3
# [s] the loop's own stall limit (SafetyConfig::stall_limit): a tick woken this late HOLDs
STALL_LIMIT = 20e-3


def holds_beyond_stalls(run: dict, window: float = 0.2) -> list[float]:
    """The times [s] at which a daemon run's record goes from ARMED to HOLD that no host stall
    explains; each HOLD is printed with its cause. A host stall stops every process of the run,
    the loop and its streams' senders alike, and the loop holds for it as it must (the stall
    limit, or a stream gone stale meanwhile): a HOLD is the stall's when one of the ticks of
    the `window` before it woke later than the stall limit."""
    from dvf_rt.codes import ARMED, HOLD

    t, safety, wake = run["t"], run["safety"], run["wake_max"]
    left = []
    for k in np.flatnonzero((safety[1:] == HOLD) & (safety[:-1] == ARMED)) + 1:
        late = wake[(t > t[k] - window) & (t <= t[k])].max()
        stalled = late > STALL_LIMIT
        cause = f"a host stall (a tick {late * 1e3:.0f} ms late)" if stalled else "no host stall"
        print(f"HOLD at {t[k]:.3f} s: {cause}")
        if not stalled:
            left.append(float(t[k]))
    return left


def start_up(netns, log, duration, *args):
    """dvf-rt up in the background; returns the process once it reports the daemon ARMED."""
    cmd = [
        sys.executable,
        "-m",
        "dvf_rt.cli",
        "up",
        "--log",
        str(log),
        "--duration",
        str(duration),
        "--lcm-url",
        URL,
        *args,
    ]
    proc = subprocess.Popen(
        netns + cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    proc.lines = []
    for line in proc.stdout:
        proc.lines.append(line)
        if "arm: ARMED" in line:
            break
    return proc


def run_keys_folder(log) -> str:
    """The folder of the keys of the run `dvf-rt up` is logging to `log`, as the daemon's
    effective configuration beside the log names it ("" for an open bus)."""
    import re

    text = Path(str(log)).with_suffix(".daemon.toml").read_text()
    return re.search(r'^keys = "([^"]*)"', text, re.M).group(1)


def console_keys(log) -> list[str]:
    """The console's key options for the run `dvf-rt up` is logging to `log`."""
    keys = run_keys_folder(log)
    return ["--key-file", f"{keys}/console.key", "--daemon-key-file", f"{keys}/daemon.key"]


def open_bus(tmp_path) -> list[str]:
    """`dvf-rt up` arguments for a run on an open bus (no keys, as a bare dvf-rtd): for the
    decoders' and validators' own refusals, which authentication would otherwise make first."""
    path = tmp_path / "open_bus.toml"
    path.write_text('[security]\nkeys = ""\n')
    return ["--config", str(path)]


def assert_replayed_whole(log, result, at_least: int = 100) -> None:
    """A replay that compared, bit for bit, every control cycle the run produced: none missing
    from the log (the daemon's final status counts the cycles it completed), none left
    uncompared, the replay not stopped early, every field's difference zero."""
    from dvf_rt.runlog import read_events

    statuses = [s for _, s in read_events(log, {STATUS_CHANNEL}) if s.component == "dvf-rtd"]
    produced = statuses[-1].cycles
    assert result["stopped"] is None, result["stopped"]
    assert result["recorded_cycles"] == produced >= at_least, (produced, result)
    assert result["cycles"] == produced, (produced, result)
    assert result["max_diff"] == dict.fromkeys(result["max_diff"], 0.0), result


class Bus:
    """dvf-rt log, dvf-rtd and peers started one by one in a namespace, stopped in reverse."""

    def __init__(
        self,
        netns,
        log,
        realtime: bool = False,
        program_path=None,
        env=None,
        daemon_args=(),
        keys: str | None = None,
    ):
        """`keys`: a deployment's folder: the daemon authenticates, the peers sign (key())."""
        self.netns, self.procs, self.keys = netns, [], keys
        self.start(*ME, "log", str(log), "--lcm-url", URL)
        time.sleep(1.0)
        daemon = program_path or program("dvf-rtd")
        realtime_flag = [] if realtime else ["--no-realtime"]
        keyed = ["--set", f'security.keys="{keys}"'] if keys else []
        self.start(daemon, "--lcm-url", URL, *realtime_flag, *daemon_args, *keyed, env=env)

    def key(self, role: str) -> list[str]:
        """A peer's key options for `role` (none on an open bus)."""
        if not self.keys:
            return []
        return [
            "--key-file",
            f"{self.keys}/{role}.key",
            "--daemon-key-file",
            f"{self.keys}/daemon.key",
        ]

    def start(self, *cmd, env=None):
        p = subprocess.Popen(
            self.netns + list(cmd),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            env=env,
        )
        self.procs.append(p)
        return p

    @staticmethod
    def kill(p) -> float:
        """SIGKILL to one of its processes; the wall-clock time [s] once it is gone."""
        p.send_signal(signal.SIGKILL)
        p.wait()
        return time.time()

    def arm(self):
        arm = subprocess.run(
            self.netns + ME + ["arm", "--lcm-url", URL, *self.key("console")],
            capture_output=True,
            text=True,
        )
        assert arm.returncode == 0, arm.stdout

    def stop(self):
        for p in reversed(self.procs):
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                p.communicate(timeout=30)


ME = [sys.executable, "-m", "dvf_rt.cli"]
