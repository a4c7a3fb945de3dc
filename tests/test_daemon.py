"""dvf-rtd with its peers: real processes over real udpm LCM, each test in a network namespace
of its own (its multicast stays on this machine and meets no other test's)."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import (
    HOST_STALL,
    URL,
    assert_replayed_whole,
    console_keys,
    logged_environment_at,
    start_up,
)

from dvf_rt import core, lcmtypes
from dvf_rt.channels import JOINT_STATE_CHANNEL, PROXY_STATE_CHANNEL, STATUS_CHANNEL
from dvf_rt.codes import ARMED, HOLD
from dvf_rt.config import Scenario
from dvf_rt.lcm_io import tool_path
from dvf_rt.metrics import summary
from dvf_rt.replay import replay
from dvf_rt.runlog import load_run, read_events, run_summary


def up(netns, tmp_path, *args, config=None, timeout=90):
    log = tmp_path / "run.lcm"
    cmd = [sys.executable, "-m", "dvf_rt.cli", "up", "--log", str(log), "--lcm-url", URL, *args]
    if config is not None:
        path = tmp_path / "daemon.toml"
        path.write_text(config)
        cmd += ["--config", str(path)]
    done = subprocess.run(netns + cmd, capture_output=True, text=True, timeout=timeout)
    return done, log


def test_daemon_arms_tracks_the_sphere_and_matches_simulate(netns, tmp_path):
    done, log = up(netns, tmp_path, "--duration", "4")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "arm: ARMED" in done.stdout and "summary:" in done.stdout
    run = load_run(log)
    assert len(run["statuses"]) >= 40  # 20 Hz
    s = run_summary(run, settle=1.0, stall=HOST_STALL)
    assert s["samples"] > 300
    sim = Scenario(duration=5.0, hand="device")
    expected = summary(sim.run(), settle=1.0)["TTE"]
    print(
        f"TTE daemon {s['TTE'] * 1e3:.4f} mm, simulate {expected * 1e3:.4f} mm; "
        f"overruns {s.get('overruns')}, HOLD episodes {s.get('hold_episodes')}"
    )
    # The daemon knows the sphere only as 500 Hz states stamped on the peer's clock: their
    # extrapolation and the clock mapping add (in quadrature) well under 2 um at 5 rad/s.
    assert np.sqrt(max(s["TTE"] ** 2 - expected**2, 0.0)) < 2e-6
    assert (tmp_path / "run.png").read_bytes()[:4] == b"\x89PNG"


PLANE = """
[controller]
feedforward = "dc"

[peers.env]
kind = "plane"
point = [0.0, 0.0, 0.015]
normal = [0.3, 0.0, 1.0]
dr = 0.003
w = 5.0
"""


def test_a_surface_known_only_from_environment_messages_is_tracked(netns, tmp_path):
    """A tilted moving plane: the daemon has never been told of it but through environment_t;
    the reference it publishes lies on it (dc: the reference at the tick's own time)."""
    done, log = up(netns, tmp_path, "--duration", "3", config=PLANE)
    assert done.returncode == 0, done.stdout + done.stderr
    run = load_run(log)
    armed = run["safety"] == ARMED
    assert armed.sum() > 200
    n = np.array([0.3, 0.0, 1.0]) / np.linalg.norm([0.3, 0.0, 1.0])
    offsets = []
    for k in np.flatnonzero(armed):
        m = run["proxy_states"][k]
        p = logged_environment_at(run, m)[:3]
        offsets.append(n @ (np.array(m.p_WD) - p))
    assert np.max(np.abs(offsets)) < 1e-9
    assert run_summary(run)["TTE"] < 1e-4


CIRCLE = """
[controller]
feedforward = "dc"

[peers.env]
kind = "circle"
center = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
r0 = 0.02
dr = 0.004
w = 5.0
"""


def test_a_curve_known_only_from_environment_messages_is_tracked(netns, tmp_path):
    """A breathing circle (holonomic, eq. 14): the published reference lies on it."""
    done, log = up(netns, tmp_path, "--duration", "3", config=CIRCLE)
    assert done.returncode == 0, done.stdout + done.stderr
    run = load_run(log)
    armed = np.flatnonzero(run["safety"] == ARMED)
    assert len(armed) > 200
    for k in armed:
        m = run["proxy_states"][k]
        r = logged_environment_at(run, m)[6]
        p = np.array(m.p_WD)
        assert abs(p[2]) < 1e-12 and abs(np.hypot(p[0], p[1]) - r) < 1e-12
    assert run_summary(run)["samples"] > 100


IDENTITY_START = """
[proxy]
position = [0.0, 0.0, 0.017]
rpy = [0.0, 0.0, 0.0]
"""


def test_replaying_the_log_through_the_core_reproduces_the_daemon_bit_for_bit(netns, tmp_path):
    done, log = up(netns, tmp_path, "--duration", "3", config=IDENTITY_START)
    assert done.returncode == 0, done.stdout + done.stderr
    assert_replayed_whole(log, replay(log), at_least=500)


STALL = """
[peers.device]
pause = [[2.5, 0.1]]
"""


def test_a_stalled_joint_stream_gives_hold_in_time_and_fresh_data_rearms(netns, tmp_path):
    done, log = up(netns, tmp_path, "--duration", "4", config=STALL)
    assert done.returncode == 0, done.stdout + done.stderr
    ticks = []  # (tick time, joint seq or -1, its time, hold) per haptic tick
    for m in load_run(log)["proxy_states"]:
        for i in range(m.num_ticks):
            ticks.append((m.t + i * 1e-3, m.joint_seq[i], m.t_joint[i], m.hold[i], m.safety))
    t, seq, t_joint, hold, _ = (np.array(c) for c in zip(*ticks))
    fed = seq >= 0
    # the pause: the one gap of about 100 ms between consecutive fed samples
    gaps = np.diff(t_joint[fed])
    g = int(np.argmax(gaps))
    print(f"the pause: {gaps[g] * 1e3:.0f} ms between samples (0.1 s asked; a host stall adds)")
    assert 0.09 < gaps[g] < 0.25, gaps[g]
    t_last = t_joint[fed][g]
    after = (t > t_last) & (t < t_last + 0.2)
    t_hold = t[after & (hold == 1)][0]
    assert t_hold - t_last <= 0.020 + 0.001 + 1e-9, (t_hold, t_last)  # stale + one tick
    # ARMED again once the stream is back, after rearm_after (0.1 s) of fresh data; a host
    # stall of the device after it resumed (a gap past the 20 ms stale limit) restarts that
    resumed = t_joint[fed][g + 1]
    rearmed = t[(t > resumed) & (hold == 0)][0]
    later = t_joint[fed][g + 1 :]
    restart = [b for a, b in zip(later, later[1:]) if b - a > 0.020 and b < rearmed]
    fresh_from = restart[-1] if restart else resumed
    assert 0.1 - 1e-9 <= rearmed - fresh_from <= 0.1 + 0.03, (rearmed, resumed, restart)
    reasons = {s.reason for _, s in read_events(log, {STATUS_CHANNEL})}
    assert "joint stream stale" in reasons and "inputs fresh again" in reasons


FREEZE = """
[safety]
environment_stale_action = "freeze"

[peers.env]
pause = [[2.5, 0.3]]
"""


def test_a_stalled_environment_freezes_the_reference_when_configured_so(netns, tmp_path):
    """safety.environment_stale_action = "freeze" and the environment peer silent for 0.3 s:
    the daemon stays ARMED and says so; past the stale limit the reference does not move
    (V_d = 0) until a fresh state, after which it moves again; the log replays bit for bit."""
    done, log = up(netns, tmp_path, "--duration", "4.5", config=FREEZE)
    assert done.returncode == 0, done.stdout + done.stderr
    run = load_run(log)
    said = [s.reason for s in run["statuses"]]
    assert "environment stale: reference frozen" in said, said
    assert "environment fresh: reference live again" in said, said
    # never HOLD for the environment (a host stall may give one of its own)
    assert not any(s.safety == HOLD and "environment" in s.reason for s in run["statuses"])
    t, t_env = run["t"], run["t_env"]
    V_d = np.array([m.V_WD for m in run["proxy_states"]])
    stale = (t - t_env > 0.05 + 0.005) & (run["safety"] == ARMED)
    live = (t - t_env < 0.02) & (run["safety"] == ARMED) & (t > 1.0)
    print(f"frozen for {stale.sum()} control cycles, live for {live.sum()}")
    assert stale.sum() > 40  # most of the 0.3 s pause, at 200 Hz
    assert np.abs(V_d[stale]).max() == 0.0
    assert np.linalg.norm(V_d[live], axis=1).max() > 1e-3  # the beating sphere, live
    assert_replayed_whole(log, replay(log), at_least=800)


def test_run_time_configuration_is_applied_whole_or_rejected_whole(netns, tmp_path):
    log = tmp_path / "run.lcm"
    proc = start_up(netns, log, 4)
    configure = [sys.executable, "-m", "dvf_rt.cli", "configure", "--lcm-url", URL]
    configure += console_keys(log)  # dvf-rt up runs authenticated
    good = subprocess.run(
        netns + configure + ["--k-p", "20"], capture_output=True, text=True, timeout=30
    )
    bad = subprocess.run(
        netns + configure + ["--k-p", "500"], capture_output=True, text=True, timeout=30
    )
    out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 0, out
    assert good.returncode == 0 and "applied seq" in good.stdout, good.stdout + good.stderr
    assert bad.returncode == 1, bad.stdout + bad.stderr
    assert "rejected seq" in bad.stdout and "k_p max(k_r, 1) T must be < 2" in bad.stdout
    assert bad.stdout.rstrip().endswith("(--k-p 500)"), bad.stdout  # the option that set it
    # the daemon ran on with the good one: the last cycles carry its seq
    states = [m for _, m in read_events(log, {PROXY_STATE_CHANNEL})]
    assert states[-1].config_seq[0] >= 0 and states[-1].safety in (1, 3)


def test_bad_configuration_file_gives_exit_2_with_file_and_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[controller]\nk_p = -3.0\n")
    done = subprocess.run(
        [str(tool_path("dvf-rtd")), "-c", str(bad)], capture_output=True, text=True, timeout=30
    )
    assert done.returncode == 2
    assert f"{bad}:controller.k_p: is -3.0; expected a number > 0" in done.stderr
    bad.write_text("[timing]\ncontrol_rate = 300\n")
    done = subprocess.run(
        [str(tool_path("dvf-rtd")), "-c", str(bad)], capture_output=True, text=True, timeout=30
    )
    assert done.returncode == 2 and f"{bad}:timing.control_rate" in done.stderr
    bad.write_text("[timing]\ncontrol_rate = 10\n")  # 100 ticks a cycle
    done = subprocess.run(
        [str(tool_path("dvf-rtd")), "-c", str(bad)], capture_output=True, text=True, timeout=30
    )
    assert done.returncode == 2 and "more than 64 haptic ticks per control cycle" in done.stderr
    done = subprocess.run(
        [str(tool_path("dvf-rtd")), "--set", "safety.joint_stale=0"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert done.returncode == 2 and "--set safety.joint_stale" in done.stderr


def test_sigterm_stops_everything_cleanly_with_the_log_and_its_manifest(netns, tmp_path):
    log = tmp_path / "run.lcm"
    proc = start_up(netns, log, 60)
    time.sleep(2.5)  # armed past the summary's 1 s settle even with a host stall on the way
    proc.send_signal(signal.SIGTERM)
    out, _ = proc.communicate(timeout=60)
    text = "".join(proc.lines) + out
    assert proc.returncode == 0, text
    assert "stopped by SIGTERM" in text
    manifest = json.loads((tmp_path / "run.lcm.json").read_text())
    assert manifest["sha256"] == hashlib.sha256(log.read_bytes()).hexdigest()
    assert manifest["channels"][PROXY_STATE_CHANNEL]["count"] > 100
    assert manifest["run_id"] != 0
    assert manifest["record_schema"] == lcmtypes.proxy_state_t.SCHEMA == 3
    assert {m.schema for _, m in read_events(log, {PROXY_STATE_CHANNEL})} == {3}
    statuses = [s for _, s in read_events(log, {STATUS_CHANNEL}) if s.component == "dvf-rtd"]
    assert statuses[-1].state == lcmtypes.status_t.STOPPED
    assert statuses[-1].safety == lcmtypes.status_t.SAFETY_STOPPED


def test_two_controllers_never_share_a_bus_and_a_held_run_is_not_reported_as_done(netns, tmp_path):
    """A second `dvf-rt up` on a bus where a daemon runs starts nothing (exit 5, naming that
    run, pointing at --lcm-url); a daemon that joins the bus later holds the first run, whose
    summary is then about its own run id and whose exit code says it did not go through."""
    import re

    me = [sys.executable, "-m", "dvf_rt.cli"]
    first = start_up(netns, tmp_path / "first.lcm", 60)
    (first_run,) = {m for line in first.lines for m in re.findall(r"dvf-rtd: run (\d+) on", line)}
    bare = None
    try:
        second = subprocess.run(
            netns + me + ["up", "--lcm-url", URL, "--out", str(tmp_path / "second")],
            capture_output=True,
            text=True,
            timeout=60,
        )
        bare = subprocess.Popen(
            netns + [str(tool_path("dvf-rtd")), "--lcm-url", URL],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        started = bare.stdout.readline()
        time.sleep(1.0)  # heard by the first daemon, which holds
    finally:
        if bare is not None:
            bare.send_signal(signal.SIGTERM)
            bare.communicate(timeout=30)
        first.send_signal(signal.SIGINT)
        out, _ = first.communicate(timeout=60)
    text = "".join(first.lines) + out
    assert second.returncode == 5 and second.stdout == "", second.stdout + second.stderr
    assert f"another dvf-rtd is on {URL}: dvf-rtd run {first_run}: ARMED" in second.stderr
    assert "--lcm-url" in second.stderr and not (tmp_path / "second").exists()
    (bare_run,) = re.findall(r"dvf-rtd: run (\d+) on", started)
    assert first.returncode == 1, text
    assert f"run {first_run} shared its bus with another dvf-rtd (run {bare_run})" in text, text
    assert f"summary: run {first_run}," in text, text


def test_up_set_reaches_the_daemon_and_a_bad_one_starts_nothing(netns, tmp_path):
    """up --set KEY=VALUE is dvf-rtd's --set, over what up sets itself: checked by the daemon
    before anything runs (exit 2 naming the key, no run folder left behind); a good one is in
    the run's effective configuration. With -q only up's own lines are printed."""
    import re

    me = [sys.executable, "-m", "dvf_rt.cli"]
    out = tmp_path / "out"
    bad = subprocess.run(
        netns + me + ["up", "--lcm-url", URL, "--out", str(out), "--set", "controller.k_p=-1"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode == 2 and "--set controller.k_p" in bad.stderr, bad.stdout + bad.stderr
    assert not out.exists() or not any(out.iterdir()), list(out.iterdir())
    log = tmp_path / "run.lcm"
    position = "proxy.position=[0.0, 0.0, 0.0234375]"  # up places the proxy itself otherwise
    proc = start_up(netns, log, 2, "-q", "--set", "controller.k_p=25", "--set", position)
    done, _ = proc.communicate(timeout=60)
    text = "".join(proc.lines) + done
    assert proc.returncode == 0, text
    # -q: up's own lines and the summary only
    assert "summary: run " in text and "[up    ] arm: ARMED" in text, text
    assert "[dvf-rtd]" not in text and "[env   ]" not in text, text
    effective = log.with_suffix(".daemon.toml").read_text()
    assert re.search(r"^k_p = 25(\.0)?\b", effective, re.M), effective
    assert re.search(r"^position = \[0(\.0)?, 0(\.0)?, 0\.0234375\]", effective, re.M), effective


def children_of(pid: int) -> list[int]:
    """The processes whose parent is `pid`, read from /proc."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def alive(pid: int) -> bool:
    """Running, not a zombie left for init to reap."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_up_killed_by_sigkill_takes_the_daemon_and_every_peer_with_it(netns, tmp_path):
    """SIGKILL gives dvf-rt up no chance to stop anything: its children stop by themselves
    (PR_SET_PDEATHSIG). Debian's lcm-logger, started apart, hears the daemon: its last ARMED
    cycle comes within 100 ms of the kill (host stalls of up to 130 ms allowed, and reported),
    and within a second no child of up is left."""
    debian = tmp_path / "debian.lcm"
    recorder = subprocess.Popen(netns + ["/usr/bin/lcm-logger", f"--lcm-url={URL}", str(debian)])
    try:
        proc = start_up(netns, tmp_path / "run.lcm", 60)
        children = children_of(proc.pid)
        assert len(children) == 4, children  # dvf-rtd, env, device, log
        time.sleep(0.3)
        killed = time.time()
        proc.kill()
        proc.wait(timeout=10)
        deadline = time.monotonic() + 5.0
        while any(alive(c) for c in children) and time.monotonic() < deadline:
            time.sleep(0.01)
        gone_after = time.time() - killed
        time.sleep(0.3)
    finally:
        recorder.send_signal(signal.SIGINT)
        recorder.wait(timeout=10)
    assert not [c for c in children if alive(c)], "children left running"
    from dvf_rt.logfile import scan

    armed = [
        e.utime
        for e in scan(debian).events
        if e.channel == PROXY_STATE_CHANNEL
        and lcmtypes.proxy_state_t.decode(e.data).safety == lcmtypes.status_t.SAFETY_ARMED
    ]
    assert armed, "the daemon never armed"
    last_armed = armed[-1] * 1e-6 - killed
    print(
        f"last ARMED cycle {last_armed * 1e3:.0f} ms after the kill; all gone in {gone_after:.2f} s"
    )
    assert last_armed <= 0.1 + 0.13, last_armed
    assert gone_after <= 1.0 + 0.13, gone_after


def test_ticks_run_to_catch_up_a_stall_are_marked_and_not_counted_as_wake_ups(netns, tmp_path):
    """After the daemon is stopped for 0.15 s (as a host stall stops it), it runs the missed
    ticks at once: each is marked slept = 0 in the log (its wake is backlog, not a wake-up
    latency), and the replay still reproduces the run bit for bit."""
    from dvf_rt.bench.system import _daemon_pid

    log = tmp_path / "run.lcm"
    proc = start_up(netns, log, 60)
    daemon = _daemon_pid(proc.pid)
    assert daemon is not None
    time.sleep(0.5)
    os.kill(daemon, signal.SIGSTOP)
    time.sleep(0.15)
    os.kill(daemon, signal.SIGCONT)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    proc.communicate(timeout=60)
    states = [m for _, m in read_events(log, {PROXY_STATE_CHANNEL})]
    wake = np.concatenate([m.wake for m in states])
    slept = np.concatenate([m.slept for m in states])
    dt = 1e-3
    assert wake.max() > 0.1  # the stall
    caught_up = wake[:-1] > dt  # the next tick was due before this one ended
    assert caught_up.sum() > 50
    assert (slept[1:][caught_up] == 0).all()
    assert slept.mean() > 0.8  # and afterwards it sleeps again
    assert_replayed_whole(log, replay(log), at_least=200)


def test_the_cli_names_the_mistake_and_its_own_usage(netns, tmp_path):
    """A mistyped option gets the subcommand's usage with the closest spelling; a mistyped
    command too; arm with no daemon listening is not a refusal (exit 4, on stderr); a closed
    pipe ends quietly."""
    me = [sys.executable, "-m", "dvf_rt.cli"]
    done = subprocess.run(me + ["up", "--duraton", "5"], capture_output=True, text=True)
    assert done.returncode == 2
    assert "usage: dvf-rt up" in done.stderr and "did you mean --duration?" in done.stderr
    done = subprocess.run(me + ["upp"], capture_output=True, text=True)
    assert done.returncode == 2 and "did you mean up?" in done.stderr, done.stderr
    arm = subprocess.run(
        netns + me + ["arm", "--lcm-url", URL, "--timeout", "0.5"], capture_output=True, text=True
    )
    assert arm.returncode == 4 and arm.stdout == "", arm.stdout + arm.stderr
    assert "no answer from dvf-rtd" in arm.stderr
    configure = subprocess.run(
        netns + me + ["configure", "--lcm-url", URL, "--timeout", "0.5"],
        capture_output=True,
        text=True,
    )
    assert configure.returncode == 4 and configure.stdout == "", configure.stdout
    assert "no answer from dvf-rtd" in configure.stderr
    read, write = os.pipe()
    os.close(read)  # the reader is gone, as `| head` is after its lines
    sim = ["sim", "--duration", "0.3", "--settle", "0.1", "--out", str(tmp_path / "x.png")]
    piped = subprocess.run(me + sim, stdout=write, stderr=subprocess.PIPE, text=True)
    os.close(write)
    assert piped.returncode == 141 and piped.stderr == "", piped.stderr


@pytest.mark.parametrize(
    "table, line, message",
    [
        ("env", 'w = "fast"', """peers.env.w = "fast": invalid float value"""),
        ("env", "w = nan", r"peers.env.w = NaN: must be finite \[rad/s\]"),
        ("env", "dr = 0.02", r"peers.env.dr = 0.02: must be finite with \|dr\| < r0"),
        ("env", "rate = 0", r"peers.env.rate = 0: must be finite and > 0 \[Hz\]"),
        ("env", "pause = 3", r"peers.env.pause = 3: expected a list of \[at, for\] pairs"),
        ("env", "wx = 5", "peers.env.wx: unknown key; expected one of .*; did you mean w?"),
        ("device", 'wrench = "figure9"', """peers.device.wrench = "figure9": invalid choice"""),
        ("device", "force = -1", r"peers.device.force = -1: must be finite and >= 0 \[N\]"),
        ("device", "axis = [0, 0]", r"peers.device.axis = \[0, 0\]: expected 3 arguments"),
        ("device", 'urdf = "nope.urdf"', "peers.device.urdf = .*: must be a URDF file"),
    ],
)
def test_up_refuses_a_peer_table_the_peer_would_refuse_before_anything_starts(
    tmp_path, table, line, message
):
    """[peers.env] and [peers.device] are read by the peers' own parsers and checks: a value
    the peer would refuse, or fail on after every process had started, is named as written
    (file:peers.TABLE.KEY = value) with what is expected; exit 2, nothing started or written."""
    import re

    config = tmp_path / "up.toml"
    config.write_text(f"[peers.{table}]\n{line}\n")
    me = [sys.executable, "-m", "dvf_rt.cli"]
    out = tmp_path / "out"
    done = subprocess.run(
        me + ["up", "--config", str(config), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2 and done.stdout == "", done.stdout + done.stderr
    assert re.search(f"{re.escape(str(config))}:{message}", done.stderr), done.stderr
    assert "Traceback" not in done.stderr and not out.exists()


def test_a_peer_refuses_its_own_bad_option_by_name_without_a_traceback():
    me = [sys.executable, "-m", "dvf_rt.cli"]
    for peer, args, message in [
        ("env", ["--rate", "0"], "dvf-rt env: --rate 0: must be finite and > 0 [Hz]"),
        ("env", ["--w", "inf"], "dvf-rt env: --w inf: must be finite [rad/s]"),
        ("device", ["--rate", "nan"], "dvf-rt device: --rate nan: must be finite and > 0"),
        ("device", ["--duration", "-1"], "dvf-rt device: --duration -1: must be finite and >= 0"),
    ]:
        done = subprocess.run(
            me + [peer, *args, "--lcm-url", "memq://"], capture_output=True, text=True, timeout=60
        )
        assert done.returncode == 2 and message in done.stderr, (peer, args, done.stderr)
        assert "Traceback" not in done.stderr and "ready" not in done.stdout


def test_the_python_side_names_the_daemons_default_channels():
    """dvf_rt.channels, the one Python spelling of each stream's channel, is dvf-rtd's own
    [channels] defaults."""
    import tomllib

    from dvf_rt.channels import DEFAULTS

    printed = subprocess.run(
        [str(tool_path("dvf-rtd")), "--print-config"], capture_output=True, text=True, timeout=30
    )
    assert tomllib.loads(printed.stdout)["channels"] == DEFAULTS


def test_daemon_help_and_exit_codes_are_documented():
    done = subprocess.run(
        [str(tool_path("dvf-rtd")), "--help"], capture_output=True, text=True, timeout=30
    )
    assert done.returncode == 0
    for code in ("0 stopped", "2 bad flags or configuration", "3 LCM could not start"):
        assert code in done.stdout
    assert core.ControllerConfig().k_p == float(
        next(
            line
            for line in subprocess.run(
                [str(tool_path("dvf-rtd")), "--print-config"],
                capture_output=True,
                text=True,
                timeout=30,
            ).stdout.splitlines()
            if line.startswith("k_p = ")
        ).split()[2]
    )


def test_the_daemon_prints_each_number_in_the_shortest_form_that_reads_back():
    """--print-config (and so docs/dvf-rtd.toml and the configuration up records) writes 0.1,
    not 0.10000000000000001: each number as Python's repr, the shortest exact form, has it."""
    import re

    printed = subprocess.run(
        [str(tool_path("dvf-rtd")), "--print-config", "--set", "controller.c_p=0.3"],
        capture_output=True,
        text=True,
        timeout=30,
        check=True,
    ).stdout
    values = [v.split("#")[0].split("=", 1)[1] for v in printed.splitlines() if " = " in v]
    numbers = re.findall(r"-?\d+\.\d+(?:e[+-]?\d+)?|-?\d+e[+-]?\d+", " ".join(values))
    assert len(numbers) > 30, numbers
    assert [n for n in numbers if n != repr(float(n))] == [], printed
    assert "c_p = 0.3  #" in printed


def test_the_documented_configuration_is_the_daemons_and_loads(tmp_path):
    doc = Path(__file__).resolve().parents[1] / "docs" / "dvf-rtd.toml"
    printed = subprocess.run(
        [str(tool_path("dvf-rtd")), "--print-config"],
        capture_output=True,
        text=True,
        timeout=30,
        check=True,
    ).stdout
    body = "\n".join(ln for ln in doc.read_text().splitlines() if not ln.startswith("#")).strip()
    assert body == printed.strip(), "regenerate docs/dvf-rtd.toml with dvf-rtd --print-config"
    again = subprocess.run(
        [str(tool_path("dvf-rtd")), "--config", str(doc), "--print-config"],
        capture_output=True,
        text=True,
        timeout=30,
        check=True,
    ).stdout
    assert again == printed


def _allowed_cpus(status_path) -> set[int]:
    """Cpus_allowed_list of /proc/<pid>[/task/<tid>]/status as a set."""
    for line in open(status_path):
        if line.startswith("Cpus_allowed_list:"):
            cpus = set()
            for part in line.split(":", 1)[1].strip().split(","):
                lo, _, hi = part.partition("-")
                cpus.update(range(int(lo), int(hi or lo) + 1))
            return cpus
    raise AssertionError(f"no Cpus_allowed_list in {status_path}")


def _descendants(pid: int) -> list[int]:
    found, todo = [], [pid]
    while todo:
        p = todo.pop()
        for task in os.listdir(f"/proc/{p}/task"):
            with open(f"/proc/{p}/task/{task}/children") as f:
                kids = [int(c) for c in f.read().split()]
            found += kids
            todo += kids
    return found


def test_up_keeps_its_peers_off_the_real_time_cpu(netns, tmp_path):
    if (os.cpu_count() or 1) < 2:
        pytest.skip("one CPU: nothing to keep apart")
    rt = os.cpu_count() - 1
    path = tmp_path / "daemon.toml"
    path.write_text(f"[realtime]\ncpu = {rt}\n")
    proc = start_up(netns, tmp_path / "run.lcm", 3, "--config", str(path))
    try:
        assert any("arm: ARMED" in line for line in proc.lines), "".join(proc.lines)
        seen = {}
        for pid in _descendants(proc.pid):
            try:
                cmd = open(f"/proc/{pid}/cmdline").read().split("\0")
                threads = {
                    t: _allowed_cpus(f"/proc/{pid}/task/{t}/status")
                    for t in os.listdir(f"/proc/{pid}/task")
                }
            except FileNotFoundError:
                continue
            name = "dvf-rtd" if cmd[0].endswith("dvf-rtd") else " ".join(cmd[2:4])
            seen[name] = threads
    finally:
        proc.communicate(timeout=120)
    peers = {n: t for n, t in seen.items() if n.startswith("dvf_rt.cli")}
    assert {"dvf_rt.cli env", "dvf_rt.cli device", "dvf_rt.cli log"} <= set(peers), seen
    for name, threads in peers.items():
        assert all(rt not in cpus for cpus in threads.values()), (name, threads)
    # The daemon: its real-time thread alone on that CPU, every other thread off it.
    daemon = list(seen["dvf-rtd"].values())
    assert sum(cpus == {rt} for cpus in daemon) == 1, daemon
    assert all(cpus == {rt} or rt not in cpus for cpus in daemon), daemon


def test_peers_on_another_host_give_the_metrics_of_a_single_host_run(tmp_path):
    """The daemon and the logger on one host, the environment and device peers on another
    (two network namespaces joined by a veth pair, udpm with ttl=1): the run tracks the sphere
    as simulate does, as the single-host test above asks of dvf-rt up."""
    from conftest import two_hosts

    from dvf_rt.config import rpy_of

    url = "udpm://239.255.76.67:7667?ttl=1"
    me = [sys.executable, "-m", "dvf_rt.cli"]
    g0 = Scenario().initial_pose()
    position = ", ".join(repr(float(x)) for x in g0[:3, 3])
    rpy = ", ".join(repr(x) for x in rpy_of(g0[:3, :3]))
    log = tmp_path / "run.lcm"
    procs = []
    with two_hosts() as (host1, host2):

        def start(prefix, *cmd):
            p = subprocess.Popen(
                prefix + list(cmd), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
            )
            procs.append(p)
            for line in p.stdout:
                if line.rstrip().endswith(": ready") or "DISARMED" in line:
                    return p
            raise AssertionError(f"{cmd[:3]} exited before it was ready")

        try:
            start(host1, *me, "log", str(log), "--lcm-url", url)
            daemon = [str(tool_path("dvf-rtd")), "--lcm-url", url, "--no-realtime"]
            daemon += ["--set", f"proxy.position=[{position}]", "--set", f"proxy.rpy=[{rpy}]"]
            start(host1, *daemon)
            env = ["--kind", "sphere", "--r0", "0.015", "--dr", "0.005", "--w", "5.0"]
            start(host2, *me, "env", "--lcm-url", url, *env, "--rate", "500")
            start(host2, *me, "device", "--lcm-url", url, "--wrench", "sinusoid")
            time.sleep(0.3)
            arm = subprocess.run(
                host2 + me + ["arm", "--lcm-url", url], capture_output=True, text=True
            )
            assert arm.returncode == 0, arm.stdout + arm.stderr
            time.sleep(4.0)
        finally:
            for p in reversed(procs):
                if p.poll() is None:
                    p.send_signal(signal.SIGINT)
                    p.communicate(timeout=30)
    run = load_run(log)
    s = run_summary(run, settle=1.0, stall=HOST_STALL)
    expected = summary(Scenario(duration=5.0, hand="device").run(), settle=1.0)["TTE"]
    print(
        f"two hosts over a veth pair: TTE {s['TTE'] * 1e3:.4f} mm over {s['samples']} cycles, "
        f"simulate {expected * 1e3:.4f} mm"
    )
    assert s["samples"] > 300
    assert np.sqrt(max(s["TTE"] ** 2 - expected**2, 0.0)) < 2e-6


def test_a_logger_stopped_for_a_host_stall_loses_nothing(netns, tmp_path):
    """The logger's process is stopped for 0.4 s (SIGSTOP: a host stall, a busy CPU) while
    dvf-rt device publishes 1 kHz joints: the kernel socket holds what arrives meanwhile
    (recv_buf_size, 4 MiB capped by net.core.rmem_max, shown by ss where the default is
    208 KiB), and LCM's queue for the handler takes the burst that follows (its default, 30
    messages, lost 171 of 200 in a 0.2 s stop). Not one sample is missing by seq."""
    import re

    from dvf_rt.lcm_io import with_receive_buffer
    from dvf_rt.logcheck import verify

    assert with_receive_buffer(URL) == URL + "&recv_buf_size=4194304"
    assert with_receive_buffer("udpm://239.255.76.67:7667") == (
        "udpm://239.255.76.67:7667?recv_buf_size=4194304"
    )
    assert with_receive_buffer(URL + "&recv_buf_size=1000") == URL + "&recv_buf_size=1000"
    assert with_receive_buffer("memq://") == "memq://"
    rmem_max = int(open("/proc/sys/net/core/rmem_max").read())
    out = tmp_path / "x.lcm"
    cli = [sys.executable, "-m", "dvf_rt.cli"]
    log = subprocess.Popen(
        netns + cli + ["log", str(out), "--lcm-url", URL, "--channels", JOINT_STATE_CHANNEL],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert "ready" in log.stdout.readline()
        ss = subprocess.run(netns + ["ss", "-uamp"], capture_output=True, text=True).stdout
        device = subprocess.Popen(
            netns + cli + ["device", "--duration", "2.5", "--lcm-url", URL],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for line in device.stdout:  # it may first say that no daemon answers
            if "ready" in line:
                break
        time.sleep(1.0)
        log.send_signal(signal.SIGSTOP)
        time.sleep(0.4)
        log.send_signal(signal.SIGCONT)
        said, _ = device.communicate(timeout=30)
    finally:
        log.send_signal(signal.SIGCONT)
        log.send_signal(signal.SIGINT)
        log.communicate(timeout=30)
    # what the device published (on a loaded host it skips the periods it missed)
    sent = int(re.search(r"sent (\d+) joint samples", said).group(1))
    # one record per socket: a line of addresses and users, then its skmem line(s)
    records = re.split(r"\n(?=\S)", ss)
    mine = [r for r in records if f"pid={log.pid}," in r]
    rb = [int(x) for r in mine for x in re.findall(r"skmem:\(r\d+,rb(\d+)", r)]
    found = verify(out)
    print(
        f"the logger's receive buffers: {rb} bytes (rmem_max {rmem_max}); "
        f"{found['events']} joint samples logged, missing by seq: {found['seq_gaps']}"
    )
    assert rb and max(rb) >= min(2 * 4194304, 2 * rmem_max) * 0.99
    assert sent > 1400, said  # the stream ran through the stop and 1 s either side of it
    assert found["events"] == sent and found["seq_gaps"] == {} and found["intact"], found
