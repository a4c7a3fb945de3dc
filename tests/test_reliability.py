"""Reliability: faults, bad input and a second controller, each against real processes over real
udpm LCM in a network namespace of its own. The fast default counts run in CI; `--full-counts`
runs the report's (docs/reliability.md). Each test prints the figure the report quotes."""

from __future__ import annotations

import json
import math
import os
import signal
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import (
    HOST_STALL,
    ME,
    URL,
    Bus,
    assert_replayed_whole,
    open_bus,
    run_keys_folder,
    start_up,
)

from dvf_rt import core
from dvf_rt.bench.system import _daemon_pid, program
from dvf_rt.channels import (
    ENVIRONMENT_CHANNEL,
    JOINT_STATE_CHANNEL,
    PROXY_STATE_CHANNEL,
    STATUS_CHANNEL,
)
from dvf_rt.codes import ARMED, HOLD
from dvf_rt.runlog import load_run, message_types, read_events
from dvf_rt.security import REFUSALS

NUMERIC = ("p_WT", "quat_WT", "p_WD", "quat_WD", "log_e", "F_T", "V_WD", "V_adm_T", "V_fb_T")
NUMERIC += ("V_ff_T", "V_cmd_T", "t_joint", "t_env", "wake")


def faults(
    netns, what: str, count: int, seed: int = 1, timeout: float = 600.0, keys: str | None = None
) -> dict:
    """The fault injector's result; with `keys` (a deployment's folder) it signs as an insider."""
    cmd = [sys.executable, "-m", "dvf_rt.peers.faults", what, URL, str(count), str(seed)]
    cmd += [keys] if keys else []
    done = subprocess.run(netns + cmd, capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def daemon_statuses(log):
    return [s for _, s in read_events(log, {STATUS_CHANNEL}) if s.component == "dvf-rtd"]


def assert_every_output_finite(log) -> int:
    """Every numeric field of every proxy state and status the daemon published is finite."""
    n = 0
    for _, m in read_events(log, {PROXY_STATE_CHANNEL}):
        for field in NUMERIC:
            assert np.isfinite(np.asarray(getattr(m, field), float)).all(), (field, m.seq)
        assert math.isfinite(m.e_p) and math.isfinite(m.e_r)
        n += 1
    for s in daemon_statuses(log):
        for field in ("max_latency", "wake_p50", "wake_p99", "compute_p50", "compute_p99"):
            assert math.isfinite(getattr(s, field)), field
    return n


def assert_within_limits(run) -> None:
    """Every command within the default speed limits, every change within the acceleration
    limits over one 200 Hz control period."""
    c = core.ControllerConfig()
    V, T, tol = run["V_cmd"], 1.0 / 200.0, 1 + 1e-9
    dV = np.diff(V, axis=0)
    assert (np.linalg.norm(V[:, :3], axis=1) <= c.w_max * tol).all()
    assert (np.linalg.norm(V[:, 3:], axis=1) <= c.v_max * tol).all()
    assert (np.linalg.norm(dV[:, :3], axis=1) <= c.alpha_max * T * tol).all()
    assert (np.linalg.norm(dV[:, 3:], axis=1) <= c.a_max * T * tol).all()


def stop(proc) -> str:
    proc.send_signal(signal.SIGTERM)
    out, _ = proc.communicate(timeout=60)
    return "".join(proc.lines) + out


def socket_drops(pid: int) -> int:
    """Datagrams the kernel dropped on process `pid`'s UDP sockets (its receive buffer was
    full): the drops column of /proc/PID/net/udp for the inodes among its descriptors."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        target = os.readlink(fd)
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    drops = 0
    for line in Path(f"/proc/{pid}/net/udp").read_text().splitlines()[1:]:
        cols = line.split()
        if cols[9] in inodes:
            drops += int(cols[12])
    return drops


def genuine_between(log, channel: str, u0: int, u1: int) -> int:
    """How many messages the run's own sender published on `channel` with utime in (u0, u1]:
    the advance of its seq (+1 per message) from the last message stamped by u0 to the last by
    u1, both where no junk is on the bus (the half second before each); 0 for a channel with
    no sender publishing by u1 (nobody, or a one-shot request such as dvf-rt arm's, answered
    before the flood: had it gone on into it, more would arrive than counted, and fail)."""

    from dvf_rt.logfile import scan

    decode = message_types()[channel].decode
    events = [e for e in scan(log).events if e.channel == channel]

    def last_seq(u):
        # logged and stamped in the half second before u: junk decoded into a message with a
        # wild seq would need both its utime and its logging time there
        seqs = []
        for e in events:
            if u - 500_000 < e.utime <= u:
                try:
                    m = decode(e.data)
                except (ValueError, struct.error, IndexError, OverflowError, MemoryError):
                    continue  # junk the logger got late
                if u - 500_000 < m.utime <= u:
                    seqs.append(m.seq)
        return max(seqs) if seqs else None

    a, b = last_seq(u0), last_seq(u1)
    if b is None:
        return 0
    assert a is not None, f"{channel}: a sender started during the flood (seq {b} by u1)"
    return b - a


def assert_every_arrival_counted(log, sent: dict, u0: int, u1: int, drops: int, signed: bool):
    """Every datagram that reached the daemon between wall times u0 and u1 [us] is counted,
    decoded (received) or not (dropped): on each channel, by the daemon's reports at u0 and
    u1, what arrived is the junk `sent` on it plus what its own sender published meanwhile
    (its seq's advance), less what the kernel dropped on the daemon's socket (`drops`, all
    channels, junk and genuine alike). On the signed bus every junk datagram that arrived is
    refused as not authentic, and nothing else is. The kernel's drops are those and a share of
    the other traffic on the port. Returns what was lost per channel."""
    statuses = daemon_statuses(log)
    s0 = max((s for s in statuses if s.utime <= u0), key=lambda s: s.utime)
    s1 = max((s for s in statuses if s.utime <= u1), key=lambda s: s.utime)

    def delta(field, channel):
        i = list(s1.channel).index(channel)
        return np.asarray(getattr(s1, field)[i]) - np.asarray(getattr(s0, field)[i])

    lost = {}
    for channel, n in sent.items():
        arrived = int(delta("received", channel) + delta("dropped", channel))
        genuine = genuine_between(log, channel, s0.utime, s1.utime)
        lost[channel] = n + genuine - arrived
        # a message in flight at either report is counted on the other side of it
        assert -2 <= lost[channel] <= drops + 2, (channel, n, genuine, arrived, drops)
        if signed:
            refused = delta("auth_refused", channel)
            why = dict(zip(REFUSALS, refused.tolist()))
            # the junk that arrived, and none of the genuine messages
            assert n - drops - 2 <= refused.sum() <= n, (channel, n, drops, why)
            assert arrived - refused.sum() <= genuine + 2, (channel, arrived, genuine, why)
            assert delta("rejected", channel) == 0, channel  # none decoded
    # the kernel's drops are every datagram on the daemon's port it could not queue: the junk
    # and the genuine messages above, and some of the others on the bus (the daemon's own
    # status and proxy states, looped back to its socket)
    others = {
        c: genuine_between(log, c, s0.utime, s1.utime) for c in set(message_types()) - set(sent)
    }
    slack = 2 * (len(sent) + len(others))
    assert -slack <= drops - sum(lost.values()) <= sum(others.values()) + slack, (
        lost,
        drops,
        others,
    )
    return lost


@pytest.mark.parametrize("bus", ["open", "signed"])
def test_junk_on_every_channel_is_dropped_and_counted_and_the_loop_keeps_its_rate(
    netns, tmp_path, full_counts, bus
):
    """Random bytes, cut-short, bit-flipped and oversized messages on every channel the daemon
    subscribes to: no crash, counted per channel, the status heartbeat at its rate, every
    output finite; on the open bus the decoders and validators refuse them, on the signed one
    (dvf-rt up's default) authentication does, every one counted with its reason. Fast: 2 000
    per channel; full: 250 000 per channel (1e6 in all)."""
    count = 250_000 if full_counts else 2_000
    log = tmp_path / "run.lcm"
    proc = start_up(netns, log, 3600, *(open_bus(tmp_path) if bus == "open" else []))
    pid = _daemon_pid(proc.pid)
    drops0, u0 = socket_drops(pid), int(time.time() * 1e6)
    t0 = time.monotonic()
    sent = faults(netns, "junk", count)["sent"]
    flood_s = time.monotonic() - t0
    time.sleep(1.0)  # the daemon reads what is left in its socket
    drops, u1 = socket_drops(pid) - drops0, int(time.time() * 1e6)
    time.sleep(0.5)
    text = stop(proc)
    assert "died" not in text and "exit codes" not in text, text  # every process lived
    lost = assert_every_arrival_counted(log, sent, u0, u1, drops, signed=bus == "signed")
    statuses = daemon_statuses(log)
    last = statuses[-1]
    dropped = dict(zip(last.channel, last.dropped))
    rejected = dict(zip(last.channel, last.rejected))
    assert last.authenticated == (bus == "signed")
    # the loop kept its rate through the flood: control cycles against the wall clock
    span = (last.utime - statuses[0].utime) * 1e-6
    rate = (last.cycles - statuses[0].cycles) / span
    outputs = assert_every_output_finite(log)
    print(
        f"junk: {sum(sent.values())} messages in {flood_s:.1f} s; every arrival counted: "
        f"{sum(lost.values())} of the junk and genuine messages did not arrive, of the {drops} "
        f"the kernel dropped on the daemon's socket (the rest: the bus's other traffic); "
        f"dropped {dropped}, rejected {rejected}; {rate:.1f} control cycles/s of 200; "
        f"{outputs} proxy states, all finite"
    )
    assert rate >= 0.99 * 200.0


@pytest.mark.parametrize("bus", ["open", "signed"])
def test_nonfinite_fields_are_rejected_counted_and_never_published(
    netns, tmp_path, full_counts, bus
):
    """Copies of the live joint and environment messages, one seq newer, with a NaN or an
    infinity in one numeric field, and configurations with a non-finite gain: each refused and
    counted, and no non-finite value ever published; on the signed bus sent by an insider with
    the run's keys, so that they pass authentication and meet the validators behind it. Fast:
    1 000; full: 1e5."""
    count = 100_000 if full_counts else 1_000
    log = tmp_path / "run.lcm"
    proc = start_up(netns, log, 3600, *(open_bus(tmp_path) if bus == "open" else []))
    keys = run_keys_folder(log) if bus == "signed" else None
    result = faults(netns, "nonfinite", count, timeout=count / 500 + 120, keys=keys)
    assert result["complete"], result
    time.sleep(0.3)
    text = stop(proc)
    assert "died" not in text and "exit codes" not in text, text
    last = daemon_statuses(log)[-1]
    rejected = dict(zip(last.channel, last.rejected))
    dropped = dict(zip(last.channel, last.dropped))
    for channel, n in result["sent"].items():
        # a corrupted copy is refused as non-finite, or it makes the live message with its seq
        # a refused duplicate; a burst of configurations overflows their queue (dropped)
        assert rejected[channel] + dropped[channel] >= n, (channel, n, rejected, dropped)
        if bus == "signed":  # all of them authentic: refused by the validators, not the tags
            auth = dict(zip(last.channel, last.auth_refused))[channel]
            assert sum(auth) == 0, (channel, auth)
    assert last.authenticated == (bus == "signed")
    outputs = assert_every_output_finite(log)
    print(
        f"non-finite: sent {result['sent']}, rejected {rejected}, dropped {dropped}; "
        f"{outputs} proxy states, all finite"
    )


def test_a_second_daemon_on_the_bus_is_detected_by_run_id_and_neither_drives(netns, tmp_path):
    """A second dvf-rtd on the same channels: it refuses to arm and says why; the first, armed,
    holds while the second is heard, and re-arms once it has gone."""
    log = tmp_path / "run.lcm"
    proc = start_up(netns, log, 3600)
    second = subprocess.Popen(
        netns + [program("dvf-rtd"), "--duration", "4", "--lcm-url", URL, "--no-realtime"],
        stderr=subprocess.PIPE,
        text=True,
    )
    second_id = int(second.stderr.readline().split("run ")[1].split()[0])
    time.sleep(0.5)
    arm = subprocess.run(
        netns
        + [sys.executable, "-m", "dvf_rt.cli", "arm", "--run-id", str(second_id)]
        + ["--lcm-url", URL, "--timeout", "1.5"],  # answered well within the second's 4 s
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert arm.returncode == 1 and "another dvf-rtd on this bus" in arm.stderr, arm.stderr
    second.communicate(timeout=30)
    assert second.returncode == 0
    time.sleep(1.5)  # the 1 s window, then rearm_after
    stop(proc)
    statuses = daemon_statuses(log)
    runs = {}
    for s in statuses:
        runs.setdefault(s.run_id, []).append(s)
    assert len(runs) == 2, runs.keys()
    first_id = statuses[0].run_id
    assert set(runs) == {first_id, second_id}
    assert all(
        s.safety == s.SAFETY_DISARMED or s.safety == s.SAFETY_STOPPED for s in runs[second_id]
    )
    assert any("another dvf-rtd on this bus" in s.message for s in runs[second_id])
    first = runs[first_id]
    held = [s for s in first if s.safety == s.SAFETY_HOLD]
    assert held and all(s.reason == "another dvf-rtd on this bus" for s in held)
    assert any(f"run {second_id}" in s.message for s in held)
    assert first[-1].safety in (first[-1].SAFETY_ARMED, first[-1].SAFETY_STOPPED)
    assert any(s.safety == s.SAFETY_ARMED and s.utime > held[-1].utime for s in first)
    # the proxy came to rest while both were on the bus, and stayed there: every cycle of the
    # HOLD from 50 ms in (the stop ramp, within the acceleration limits, is shorter) is still
    run = load_run(log)
    during = run["safety"] == HOLD
    assert during.sum() >= 20, during.sum()  # HOLD lasted (the 1 s window, then rearm_after)
    start = np.flatnonzero(during)[0]
    settled = during & (run["t"] >= run["t"][start] + 0.05)
    assert settled.sum() >= 10 and np.abs(run["V_cmd"][settled]).max() < 1e-9


def test_up_notices_a_killed_daemon_within_150_ms_and_says_so(netns, tmp_path, full_counts):
    """SIGKILL to dvf-rtd under dvf-rt up: up says which component died and how within 150 ms
    (it polls its children every 20 ms), stops the others and exits non-zero. Fast: 3 trials;
    full: 20."""
    trials = 20 if full_counts else 3
    delays = []
    for k in range(trials):
        proc = start_up(netns, tmp_path / f"run{k}.lcm", 3600)
        pid = _daemon_pid(proc.pid)
        assert pid is not None
        time.sleep(0.3)
        os.kill(pid, signal.SIGKILL)
        t_kill = time.monotonic()
        said = None
        for line in proc.stdout:
            proc.lines.append(line)
            if "dvf-rtd died (signal 9)" in line:
                said = time.monotonic() - t_kill
                break
        proc.communicate(timeout=60)
        assert said is not None, "".join(proc.lines)
        assert proc.returncode != 0
        delays.append(said)
    print(f"SIGKILL noticed in {max(delays) * 1e3:.0f} ms at worst over {trials} trials")
    # one host stall (60-130 ms, a few every 10 s) may land in one trial: reported, tolerated
    assert sorted(delays)[-2 if trials > 1 else -1] < 0.150, delays


class Lines:
    """A child's output lines as they come, each with the monotonic time it arrived."""

    def __init__(self, proc):
        self.got: list[tuple[float, str]] = []
        self.thread = threading.Thread(target=self._read, args=(proc,), daemon=True)
        self.thread.start()

    def _read(self, proc):
        try:
            for line in proc.stdout:
                self.got.append((time.monotonic(), line.rstrip()))
        except (ValueError, OSError):  # closed when the process is stopped
            pass

    def first(self, text: str, after: float, timeout: float = 2.0) -> float | None:
        """The arrival time of the first line holding `text` after `after`, waiting for it."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            hit = next((t for t, line in list(self.got) if t > after and text in line), None)
            if hit is not None:
                return hit
            time.sleep(0.005)
        return None


def test_peers_notice_a_killed_daemon_by_its_heartbeat_and_a_restarted_one(
    netns, tmp_path, full_counts
):
    """SIGKILL to dvf-rtd with the logger, environment and device peers running on their own
    (no dvf-rt up): each says within 150 ms that the daemon went silent, keeps publishing, and
    says so when a restarted daemon (a new run id) is heard. Fast: 3 kills; full: 20."""
    trials = 20 if full_counts else 3
    bus = Bus(netns, tmp_path / "run.lcm")
    watchers = {"log": Lines(bus.procs[0])}
    watchers["env"] = Lines(bus.start(*ME, "env", "--lcm-url", URL))
    watchers["device"] = Lines(bus.start(*ME, "device", "--lcm-url", URL))
    delays = {name: [] for name in watchers}
    try:
        daemon = bus.procs[1]
        time.sleep(1.0)
        for _ in range(trials):
            daemon.send_signal(signal.SIGKILL)
            daemon.wait()
            t_kill = time.monotonic()
            for name, lines in watchers.items():
                said = lines.first("dvf-rtd silent", t_kill)
                assert said is not None, (name, lines.got[-5:])
                delays[name].append(said - t_kill)
            t_restart = time.monotonic()
            daemon = bus.start(program("dvf-rtd"), "--lcm-url", URL, "--no-realtime")
            for name, lines in watchers.items():
                back = lines.first("a new run", t_restart, timeout=5.0)
                assert back is not None, (name, lines.got[-5:])
            time.sleep(0.3)
    finally:
        bus.stop()
    worst = {name: max(d) for name, d in delays.items()}
    print(
        f"killed daemon noticed by its heartbeat over {trials} kills, at worst: "
        + ", ".join(f"{name} {w * 1e3:.0f} ms" for name, w in worst.items())
    )
    # a host stall (60-130 ms, a few every 10 s) may land in one trial: reported, tolerated
    for name, d in delays.items():
        assert sorted(d)[-2 if trials > 1 else -1] < 0.150, (name, d)
    # every restarted daemon came up DISARMED (its first status, by run id)
    first = {}
    for s in daemon_statuses(tmp_path / "run.lcm"):
        first.setdefault(s.run_id, s.safety)
    assert len(first) == trials + 1 and set(first.values()) == {0}, first
    # and the device and environment went on publishing through every kill
    events = read_events(tmp_path / "run.lcm", {JOINT_STATE_CHANNEL, ENVIRONMENT_CHANNEL})
    seqs = {}
    for channel, m in events:
        seqs.setdefault(channel, []).append(m.seq)
    for channel, s in seqs.items():
        span = s[-1] - s[0] + 1
        assert (span - len(set(s))) / span < 0.01, channel  # loss is not what is tested


def test_a_restarted_device_is_followed_again_after_hold(netns, tmp_path):
    """The device peer killed, then restarted (its seq counts from 0 again): HOLD while it is
    gone, the new stream followed after 50 samples, ARMED again after rearm_after."""
    log = tmp_path / "run.lcm"
    bus = Bus(netns, log)
    bus.start(*ME, "env", "--lcm-url", URL)
    device = bus.start(*ME, "device", "--lcm-url", URL)
    time.sleep(1.5)
    bus.arm()
    time.sleep(0.5)
    device.send_signal(signal.SIGKILL)
    device.wait()
    time.sleep(0.5)
    bus.start(*ME, "device", "--lcm-url", URL)
    time.sleep(2.0)
    bus.stop()
    statuses = daemon_statuses(log)
    reasons = [(s.safety, s.reason) for s in statuses]
    # (a host stall can add a HOLD of its own: "loop stalled past the stale limit")
    held = [k for k, (state, why) in enumerate(reasons) if state == 2 and "joint" in why]
    assert held, reasons
    assert any(state == 1 and why == "inputs fresh again" for state, why in reasons[held[0] :])
    seqs = [s for _, m in read_events(log, {PROXY_STATE_CHANNEL}) for s in m.joint_seq if s >= 0]
    restart = next(k for k in range(1, len(seqs)) if seqs[k] < seqs[k - 1])
    print(f"device restarted: followed again from seq {seqs[restart]} (the 50th of the new count)")
    assert 49 <= seqs[restart] <= 60


def test_a_reference_jump_keeps_every_command_within_the_limits(netns, tmp_path):
    """The sphere's centre jumps 10 mm between two environment messages (for the tool above it
    the reference moves 10 mm and turns about 30 degrees): every command within the speed
    limits and every change within the acceleration limits, the tool on the new reference."""
    log = tmp_path / "run.lcm"
    bus = Bus(netns, log)
    bus.start(sys.executable, "-m", "dvf_rt.peers.faults", "jump", URL, "6", "0")
    bus.start(*ME, "device", "--lcm-url", URL, "--wrench", "none")
    time.sleep(0.8)
    bus.arm()  # the jump comes 2 s after the environment peer started, the tool settled
    time.sleep(3.5)
    bus.stop()
    run = load_run(log)
    V, armed = run["V_cmd"], run["safety"] == ARMED
    assert_within_limits(run)
    limited = int(np.count_nonzero(run["status"] & int(core.Status.ACCEL_LIMITED)))
    jump = int(np.argmax(np.nan_to_num(run["e_p"]) > 0.005))  # the first cycle after it
    assert run["e_p"][jump] > 0.009 and run["e_r"][jump] > 0.5 and armed[jump]
    assert run["e_p"][-1] < 1e-4  # on the new reference
    print(
        f"reference jump: {run['e_p'][jump] * 1e3:.1f} mm and {run['e_r'][jump]:.2f} rad, "
        f"{len(V)} cycles all within the "
        f"limits ({limited} acceleration-limited), settled to {run['e_p'][-1] * 1e6:.1f} um"
    )


def test_no_multicast_route_fails_fast_with_the_fix_and_exit_3():
    """LCM cannot start without a multicast route: dvf-rtd says how to add one, exit 3."""
    from dvf_rt import netns as ns

    if not ns.available():
        import pytest

        pytest.skip("needs root for a network namespace without a route")
    name = f"dvf_noroute_{os.getpid()}"
    subprocess.run(["ip", "netns", "add", name], check=True)
    try:
        subprocess.run(["ip", "netns", "exec", name, "ip", "link", "set", "lo", "up"], check=True)
        t0 = time.monotonic()
        done = subprocess.run(
            ["ip", "netns", "exec", name, program("dvf-rtd")]
            + ["--no-realtime", "--duration", "5"],
            capture_output=True,
            text=True,
            timeout=30,
        )
        took = time.monotonic() - t0
    finally:
        subprocess.run(["ip", "netns", "del", name], check=False)
    assert done.returncode == 3, done.stderr
    assert "ip route add 224.0.0.0/4 dev lo" in done.stderr
    print(f"no multicast route: exit 3 after {took:.2f} s")
    assert took < 2.0


def test_the_fault_injector_refuses_bad_arguments_with_exit_2():
    for args in (
        [],
        ["junk", URL, "x", "1"],
        ["boom", URL, "1", "1"],
        ["junk", "bad://", "1", "1"],
    ):
        done = subprocess.run(
            [sys.executable, "-m", "dvf_rt.peers.faults", *args], capture_output=True, text=True
        )
        assert done.returncode == 2 and "faults: " in done.stderr, (args, done.stderr)
        assert "Traceback" not in done.stderr


def relayed(bus, kind: str, seconds: float):
    """The environment and device peers on the raw channels, `faults KIND` relaying them (a
    signing relay with the bus's keys)."""
    bus.start(
        *ME, "env", "--lcm-url", URL, "--channel", "DVF_ENVIRONMENT_RAW", *bus.key("environment")
    )
    bus.start(*ME, "device", "--lcm-url", URL, "--channel", "DVF_JOINT_RAW", *bus.key("device"))
    keys = [bus.keys] if bus.keys else []
    return bus.start(
        sys.executable, "-m", "dvf_rt.peers.faults", kind, URL, str(seconds), "1", *keys
    )


def relay_result(relay) -> dict:
    out, _ = relay.communicate(timeout=60)
    assert relay.returncode == 0, out
    return json.loads(out.strip().splitlines()[-1])


def test_joint_samples_duplicated_swapped_backwards_in_time_or_after_a_gap(netns, tmp_path):
    """Through a relay: each sample twice, pairs swapped, a copy one seq newer stamped 20 ms
    earlier after each sample, then 0.15 s of nothing. The newest by seq is used; every
    duplicate, late and time-reversed sample is refused and counted (exactly one refusal
    each); the gap is HOLD for a stale stream, never a jump; the log still replays bit for
    bit."""
    from dvf_rt.replay import replay

    log = tmp_path / "run.lcm"
    bus = Bus(netns, log)
    relay = relayed(bus, "disorder", 6)
    time.sleep(1.5)
    bus.arm()  # armed before the first fault, 2 s into the relay
    result = relay_result(relay)
    time.sleep(0.2)
    bus.stop()
    sent = result["sent"]
    statuses = daemon_statuses(log)
    refused = statuses[-1].rejected[0]
    expected = sent["duplicated"] + sent["swapped"] + sent["backwards"]
    print(f"disorder: {sent}; the daemon refused {refused} joint samples (expected {expected})")
    assert statuses[-1].channel[0] == JOINT_STATE_CHANNEL and statuses[-1].dropped[0] == 0
    assert min(sent["duplicated"], sent["swapped"], sent["backwards"]) > 200
    assert refused == expected
    seqs = np.array([s for _, m in read_events(log, {PROXY_STATE_CHANNEL}) for s in m.joint_seq])
    used = seqs[seqs >= 0]
    assert (np.diff(used) > 0).all() and (used % 2 == 0).all()  # never a copy, never back
    reasons = [(s.safety, s.reason) for s in statuses]
    held = [k for k, (state, why) in enumerate(reasons) if state == 2 and "joint" in why]
    assert held, reasons
    assert any(state == 1 and why == "inputs fresh again" for state, why in reasons[held[0] :])
    run = load_run(log)
    assert_within_limits(run)
    assert_every_output_finite(log)
    assert_replayed_whole(log, replay(log), at_least=200)


@pytest.mark.parametrize("bus", ["open", "signed"])
def test_a_flood_at_10x_with_junk_keeps_the_rate_and_uses_the_newest_data(netns, tmp_path, bus):
    """The joint and environment streams at 10 times their rate (every copy newer by seq)
    plus junk on every channel, after 3 s at their own rate: the loop keeps its status rate,
    the compute time's p99 stays within 2x of the quiet part's, the newest sample is the one
    used. Signed: the relay holds the keys and signs every copy and the junk, so each is
    verified in the receive thread (and the junk then meets the decoders)."""
    from dvf_rt.security import deployment_keys

    realtime = os.geteuid() == 0
    log = tmp_path / "run.lcm"
    keys = str(deployment_keys(tmp_path / "keys")) if bus == "signed" else None
    bus = Bus(netns, log, realtime=realtime, keys=keys)
    relay = relayed(bus, "flood", 7)
    time.sleep(1.5)
    bus.arm()
    result = relay_result(relay)
    bus.stop()
    statuses = daemon_statuses(log)
    received = np.array([s.received[0] for s in statuses], float)
    utime = np.array([s.utime for s in statuses], float) * 1e-6
    rate = np.diff(received) / np.diff(utime)  # joint messages per second, each window
    windows = statuses[1:]
    quiet = [w for w, r in zip(windows, rate) if 500 < r < 2000 and w.safety == ARMED]
    # Flooded: at least 4x the device's 1 kHz (the relay, Python on a shared 2-core machine,
    # reaches 6-10x the rate it is asked for, 10x, by how busy the host is; it says which).
    loud = [w for w, r in zip(windows, rate) if r > 4000]
    assert len(quiet) >= 10 and len(loud) >= 40, (len(quiet), len(loud), result)
    factor = float(np.median([r for r in rate if r > 4000])) / 1000.0
    span = loud[-1].utime * 1e-6 - loud[0].utime * 1e-6
    status_rate = (loud[-1].seq - loud[0].seq) / span  # as sent (the logger may lose some)
    logged = (len(loud) - 1) / (loud[-1].seq - loud[0].seq)
    cycles_rate = (loud[-1].cycles - loud[0].cycles) / span
    p99_quiet = float(np.median([w.compute_p99 for w in quiet]))
    p99_loud = float(np.median([w.compute_p99 for w in loud]))
    # Per tick that took a sample: its seq and its age (tick time - sample time), quiet and
    # flooded. Newest data: no queue of old samples building up (the age stays within a tick
    # of the sampling) and never a sample older than one already used.
    flood_from, quiet_until = loud[0].utime, quiet[-1].utime
    used, age, waited = [], {"quiet": [], "loud": []}, {"quiet": [], "loud": []}
    for _, m in read_events(log, {PROXY_STATE_CHANNEL}):
        arrived = {  # this cycle's joint samples: when each reached the daemon
            seq: t
            for stream, seq, t in zip(m.arrival_stream, m.arrival_seq, m.arrival_t_recv)
            if stream == 0
        }
        for i in range(m.num_ticks):
            if m.joint_seq[i] < 0:
                continue
            phase = "loud" if m.utime > flood_from else "quiet" if m.utime < quiet_until else None
            if phase:
                age[phase].append(m.t + i * 1e-3 - m.t_joint[i])
                if m.joint_seq[i] in arrived:
                    waited[phase].append(m.t + i * 1e-3 - arrived[m.joint_seq[i]])
            if phase == "loud":
                used.append(m.joint_seq[i])
    used = np.array(used)
    age_quiet, age_loud = (float(np.median(age[k])) for k in ("quiet", "loud"))
    # in the daemon: from its arrival to the tick that used it (the relay's own lag apart)
    wait_quiet, wait_loud = (float(np.percentile(waited[k], 99)) for k in ("quiet", "loud"))
    # the last copy of its burst: how often a burst arrived whole before the tick
    newest = float(np.mean(used % result["factor"] == result["factor"] - 1))
    dropped = statuses[-1].dropped
    print(
        f"flood ({result['sent']}, {factor:.1f}x the joint rate received, "
        f"{'SCHED_FIFO' if realtime else 'SCHED_OTHER'}): status "
        f"{status_rate:.2f}/s of 20, {cycles_rate:.1f} control cycles/s of 200; compute p99 "
        f"{p99_loud * 1e6:.1f} us flooded, {p99_quiet * 1e6:.1f} us quiet "
        f"({p99_loud / p99_quiet:.2f}x); sample age at use {age_loud * 1e3:.2f} ms flooded, "
        f"{age_quiet * 1e3:.2f} ms quiet, of which in the daemon (p99) {wait_loud * 1e3:.2f} ms "
        f"flooded, {wait_quiet * 1e3:.2f} ms quiet ({newest * 100:.0f} % the last copy of its "
        "burst); "
        f"undecodable dropped {list(dropped)}; the logger kept {logged * 100:.0f} % of the "
        "statuses"
    )
    assert status_rate >= 0.99 * 20 and cycles_rate >= 0.99 * 200
    assert p99_loud <= 2.0 * p99_quiet
    # no queue building up in the daemon: a sample is used within a tick (1 ms) of its
    # arrival, flooded as when quiet (its age since sampling adds the relay's own lag, which
    # on a busy host grows when the Python relay cannot keep up: reported, not judged)
    assert wait_loud < 1.5e-3 and (np.diff(used) > 0).all()
    assert_within_limits(load_run(log))
    assert_every_output_finite(log)
    last = statuses[-1]
    assert last.authenticated == (keys is not None)
    if keys:  # every copy authentic, the junk too: none refused by its tag
        assert all(sum(r) == 0 for r in last.auth_refused), list(last.auth_refused)


def cpu_times() -> dict[str, tuple[int, int]]:
    """Per CPU, (idle + iowait, all) jiffies from /proc/stat."""
    out = {}
    for line in Path("/proc/stat").read_text().splitlines():
        if line.startswith("cpu") and line[3].isdigit():
            f = [int(x) for x in line.split()[1:9]]
            out[line.split()[0]] = (f[3] + f[4], sum(f))
    return out


@pytest.mark.parametrize("realtime", [True, False], ids=["fifo", "sched_other"])
def test_cpu_contention_counts_overruns_holds_past_the_stale_limit_and_stays_safe(
    netns, tmp_path, realtime
):
    """Busy processes on every core while dvf-rt up runs armed: two per CPU for 2 s, then (with
    SCHED_FIFO) one SCHED_FIFO loop per CPU below the daemon's priority for 1 s, which starves
    the peers and the daemon's LCM thread. The load is seen to run (every CPU over 90 % busy,
    from /proc/stat). On SCHED_FIFO the daemon wakes on time through the busy phase (p99.9
    under the 1 ms tick, no tick past the stall limit but a host stall), counts its overruns,
    is in HOLD at every tick whose newest joint sample is older than the stale limit (plus the
    tick that notices), and every command stays within the limits and finite. The positive
    control: the same load against the daemon on SCHED_OTHER makes its ticks late (at least
    10 woken over 1 ms late; about 20-40 measured, against 0-1 on SCHED_FIFO)."""
    if realtime and os.geteuid() != 0:
        pytest.skip("SCHED_FIFO needs root (CI runs as root)")
    log = tmp_path / "run.lcm"
    proc = start_up(netns, log, 7, *(() if realtime else ("--set", "realtime.enabled=false")))
    cpus = os.cpu_count() or 1
    before, t0 = cpu_times(), time.time()
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2 * cpus)]
    time.sleep(2.0)
    after, t1 = cpu_times(), time.time()
    for b in busy:
        b.kill()
        b.wait()
    if realtime:  # each ends itself after 1 s: nothing else may run to stop it
        fifo = (
            "import os, time\n"
            "os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(10))\n"
            "end = time.monotonic() + 1.0\n"
            "while time.monotonic() < end: pass\n"
        )
        starve = [subprocess.Popen([sys.executable, "-c", fifo]) for _ in range(cpus)]
        for b in starve:
            b.wait()
    out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 0, "".join(proc.lines) + out
    saturation = {c: 1 - (after[c][0] - before[c][0]) / (after[c][1] - before[c][1]) for c in after}
    assert min(saturation.values()) > 0.9, saturation  # the load really ran
    run = load_run(log)
    dt, stale, stall = 1e-3, 0.02, 0.02  # the defaults: tick, joint_stale, stall_limit
    late = unsafe = 0
    t_last = None
    armed_once = False
    wake = []  # [s] the busy phase's wake-ups (ticks that slept), its first 0.1 s left out
    for m in run["proxy_states"]:
        busy_phase = t0 + 0.1 < m.utime * 1e-6 < t1
        for i in range(m.num_ticks):
            if m.joint_seq[i] >= 0:
                t_last = m.t_joint[i]
            t = m.t + i * dt
            armed_once |= m.hold[i] == 0
            if armed_once and t_last is not None and t - t_last > stale + dt:
                late += 1
                unsafe += m.hold[i] == 0
            if busy_phase and m.slept[i]:
                wake.append(m.wake[i])
    wake = np.array(wake)
    host = int(np.sum(wake > HOST_STALL))
    last = daemon_statuses(log)[-1]
    print(
        f"CPU contention ({'SCHED_FIFO' if realtime else 'SCHED_OTHER'}): CPUs "
        + ", ".join(f"{v:.0%}" for v in saturation.values())
        + f" busy; busy phase: {len(wake)} wake-ups, p50 {np.median(wake) * 1e6:.0f} us, "
        f"p99.9 {np.percentile(wake, 99.9) * 1e6:.0f} us, {np.sum(wake > 1e-3)} over 1 ms, "
        f"{host} host stalls; {last.overruns} overruns, {last.hold_episodes} HOLD episodes, "
        f"{late} ticks past the stale limit, {unsafe} of them not in HOLD"
    )
    assert len(wake) > 1500, len(wake)  # the busy phase was logged (1.9 s at 1 kHz)
    assert unsafe == 0
    assert_within_limits(run)
    assert_every_output_finite(log)
    if realtime:
        assert np.percentile(wake[wake <= HOST_STALL], 99.9) < 1e-3
        assert not np.any((wake > stall) & (wake <= HOST_STALL)), np.sort(wake)[-5:]
        assert late > 0  # the SCHED_FIFO phase starved the joint stream past the limit
    else:
        assert np.sum(wake > 1e-3) >= 10, np.sort(wake)[-20:]


def sanitized_daemon() -> str:
    """dvf-rtd built with AddressSanitizer and UBSan (DVF_SANITIZE) in build/asan, configured
    and built on first use (a few minutes; later runs only rebuild what changed)."""
    import shutil

    import pytest

    root = Path(__file__).resolve().parents[1]
    build = root / "build" / "asan"
    cmake = shutil.which("cmake")
    if cmake is None:
        pytest.skip("cmake is needed to build the sanitized daemon")
    if not (build / "CMakeCache.txt").exists():
        subprocess.run(
            [cmake, "-S", str(root), "-B", str(build), "-DDVF_SANITIZE=ON"]
            + ["-DDVF_BUILD_PYTHON=OFF", "-DDVF_BUILD_TESTS=OFF", "-DCMAKE_BUILD_TYPE=Release"],
            check=True,
            capture_output=True,
        )
    done = subprocess.run(
        [cmake, "--build", str(build), "--target", "dvf-rtd", "-j", str(os.cpu_count() or 1)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return str(build / "dvf-rtd")


def test_a_sanitized_daemon_survives_the_junk_and_nonfinite_fuzz(netns, tmp_path, full_counts):
    """The fuzz of the junk and non-finite tests against dvf-rtd built with AddressSanitizer
    and UBSan (any finding aborts it): it runs through, armed, and stops cleanly with no
    report. Fast: 8 000 junk and 1 100 non-finite messages; full: 1e6 and 110 000."""
    program_path = sanitized_daemon()
    junk_count, nonfinite_count = (250_000, 100_000) if full_counts else (2_000, 1_000)
    log = tmp_path / "run.lcm"
    env = dict(
        os.environ,
        ASAN_OPTIONS="abort_on_error=1:detect_leaks=1",
        UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1",
    )
    urdf = Path(__file__).resolve().parents[1] / "python" / "dvf_rt" / "data" / "phantom_omni.urdf"
    bus = Bus(
        netns,
        log,
        program_path=program_path,
        env=env,
        daemon_args=["--set", f'device.urdf="{urdf}"'],
    )
    bus.start(*ME, "env", "--lcm-url", URL)
    bus.start(*ME, "device", "--lcm-url", URL)
    time.sleep(2.0)  # ASan slows the start
    bus.arm()
    daemon = bus.procs[1]
    drops0, u0 = socket_drops(daemon.pid), int(time.time() * 1e6)
    junk = faults(netns, "junk", junk_count)
    time.sleep(1.0)  # the daemon reads what is left in its socket
    drops, u1 = socket_drops(daemon.pid) - drops0, int(time.time() * 1e6)
    bad = faults(netns, "nonfinite", nonfinite_count)
    assert daemon.poll() is None, "the sanitized daemon died"
    daemon.send_signal(signal.SIGTERM)
    out, _ = daemon.communicate(timeout=60)
    bus.stop()
    sent = sum(junk["sent"].values()) + sum(bad["sent"].values())
    print(f"sanitized dvf-rtd: {sent} fuzzed messages, exit {daemon.returncode}, no report")
    assert "Sanitizer" not in out and "runtime error" not in out, out[-3000:]
    assert daemon.returncode == 0, out[-3000:]
    assert assert_every_output_finite(log) > 500  # it ran the whole time
    # its counters account for every junk datagram that reached it, as the plain build's do
    assert_every_arrival_counted(log, junk["sent"], u0, u1, drops, signed=False)


def _peer_pid(root: int, peer: str) -> int:
    """The pid of `python -m dvf_rt.cli PEER` below process `root`."""
    todo = [root]
    while todo:
        p = todo.pop()
        for task in os.listdir(f"/proc/{p}/task"):
            with open(f"/proc/{p}/task/{task}/children") as f:
                for child in map(int, f.read().split()):
                    cmd = open(f"/proc/{child}/cmdline").read().split("\0")
                    if cmd[1:4] == ["-m", "dvf_rt.cli", peer]:
                        return child
                    todo.append(child)
    raise AssertionError(f"no {peer} peer below {root}")


def test_up_says_which_peer_died_and_how(netns, tmp_path):
    """SIGKILL to each peer of dvf-rt up in turn (environment, device, logger, and the
    simulated arm under --robot kdl): up names it and its signal, stops the others and exits
    1."""
    for peer, args in (("env", ()), ("device", ()), ("log", ()), ("robot", ("--robot", "kdl"))):
        proc = start_up(netns, tmp_path / f"{peer}.lcm", 3600, *args)
        os.kill(_peer_pid(proc.pid, peer), signal.SIGKILL)
        out, _ = proc.communicate(timeout=60)
        said = "".join(proc.lines) + out
        assert f"{peer} died (signal 9)" in said, said
        assert proc.returncode == 1, said
    print("up named each killed peer (env, device, log, robot) with its signal, exit 1")


def test_the_daemon_holds_without_its_environment_and_runs_on_without_a_logger(netns, tmp_path):
    """Peers killed under a running daemon: the environment peer gone is HOLD ("environment
    stale"), and ARMED again when a new one publishes; a logger gone changes nothing (a second
    logger sees the daemon ARMED throughout)."""
    log = tmp_path / "run.lcm"
    bus = Bus(netns, log)
    other_log = bus.start(*ME, "log", str(tmp_path / "other.lcm"), "--lcm-url", URL)
    env = bus.start(*ME, "env", "--lcm-url", URL)
    bus.start(*ME, "device", "--lcm-url", URL)
    time.sleep(1.5)
    bus.arm()
    time.sleep(0.5)
    t_log = bus.kill(other_log)
    time.sleep(0.8)
    t_env = bus.kill(env)
    time.sleep(0.5)
    bus.start(*ME, "env", "--lcm-url", URL)
    time.sleep(1.5)
    bus.stop()
    statuses = [(s.utime * 1e-6, s.safety, s.reason) for s in daemon_statuses(log)]
    between = [(st, why) for t, st, why in statuses if t_log < t < t_env]
    # the logger gone changes nothing (a host stall may give a HOLD of its own)
    assert between and all(st == 1 or "stalled" in why for st, why in between), statuses
    after = [(st, why) for t, st, why in statuses if t > t_env]
    held = [k for k, (st, why) in enumerate(after) if st == 2 and why == "environment stale"]
    assert held, after
    assert any(st == 1 and why == "inputs fresh again" for st, why in after[held[0] :]), after
    print("logger killed: ARMED on; environment killed: HOLD, ARMED again with a new one")
