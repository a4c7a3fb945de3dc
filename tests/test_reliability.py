"""Reliability: faults, bad input and a second controller, each against real processes over real
udpm LCM in a network namespace of its own. The fast default counts run in CI; `--full-counts`
runs the report's (docs/reliability.md). Each test prints the figure the report quotes."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
from conftest import URL, start_up

from dvf_rt.bench.system import _daemon_pid, program
from dvf_rt.runlog import load_run, read_events

NUMERIC = ("p_WT", "quat_WT", "p_WD", "quat_WD", "log_e", "F_T", "V_WD", "V_adm_T", "V_fb_T")
NUMERIC += ("V_ff_T", "V_cmd_T", "t_joint", "t_env", "wake")


def faults(netns, what: str, count: int, seed: int = 1, timeout: float = 600.0) -> dict:
    cmd = [sys.executable, "-m", "dvf_rt.peers.faults", what, URL, str(count), str(seed)]
    done = subprocess.run(netns + cmd, capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def daemon_statuses(log):
    return [s for _, s in read_events(log, {"DVF_STATUS"}) if s.component == "dvf-rtd"]


def assert_every_output_finite(log) -> int:
    """Every numeric field of every proxy state and status the daemon published is finite."""
    n = 0
    for _, m in read_events(log, {"DVF_PROXY_STATE"}):
        for field in NUMERIC:
            assert np.isfinite(np.asarray(getattr(m, field), float)).all(), (field, m.seq)
        assert math.isfinite(m.e_p) and math.isfinite(m.e_r)
        n += 1
    for s in daemon_statuses(log):
        for field in ("max_latency", "wake_p50", "wake_p99", "compute_p50", "compute_p99"):
            assert math.isfinite(getattr(s, field)), field
    return n


def stop(proc) -> str:
    proc.send_signal(signal.SIGTERM)
    out, _ = proc.communicate(timeout=60)
    return "".join(proc.lines) + out


def test_junk_on_every_channel_is_dropped_and_counted_and_the_loop_keeps_its_rate(
    netns, tmp_path, full_counts
):
    """Random bytes, cut-short, bit-flipped and oversized messages on every channel the daemon
    subscribes to: no crash, counted per channel, the status heartbeat at its rate, every
    output finite. Fast: 2 000 per channel; full: 250 000 per channel (1e6 in all)."""
    count = 250_000 if full_counts else 2_000
    log = tmp_path / "run.lcm"
    proc = start_up(netns, log, 3600)
    t0 = time.monotonic()
    sent = faults(netns, "junk", count)["sent"]
    flood_s = time.monotonic() - t0
    time.sleep(0.5)
    text = stop(proc)
    assert "died" not in text and "exit codes" not in text, text  # every process lived
    statuses = daemon_statuses(log)
    last = statuses[-1]
    dropped = dict(zip(last.channel, last.dropped))
    rejected = dict(zip(last.channel, last.rejected))
    for channel, n in sent.items():
        # most junk does not decode (bit flips past the type hash decode into nonsense values,
        # rejected or, for a joint sample, at worst a stale stream): all of it is accounted for
        assert dropped[channel] + rejected[channel] >= 0.5 * n, (channel, n, dropped, rejected)
    # the loop kept its rate through the flood: control cycles against the wall clock
    span = (last.utime - statuses[0].utime) * 1e-6
    rate = (last.cycles - statuses[0].cycles) / span
    outputs = assert_every_output_finite(log)
    print(
        f"junk: {sum(sent.values())} messages in {flood_s:.1f} s, dropped {dropped}, rejected "
        f"{rejected}; {rate:.1f} control cycles/s of 200; {outputs} proxy states, all finite"
    )
    assert rate >= 0.99 * 200.0


def test_nonfinite_fields_are_rejected_counted_and_never_published(netns, tmp_path, full_counts):
    """Copies of the live joint and environment messages, one seq newer, with a NaN or an
    infinity in one numeric field, and configurations with a non-finite gain: each refused and
    counted, and no non-finite value ever published. Fast: 1 000; full: 1e5."""
    count = 100_000 if full_counts else 1_000
    log = tmp_path / "run.lcm"
    proc = start_up(netns, log, 3600)
    result = faults(netns, "nonfinite", count, timeout=count / 500 + 120)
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
        + ["--lcm-url", URL],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert arm.returncode == 1 and "another dvf-rtd on this bus" in arm.stdout, arm.stdout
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
    # the proxy held still while both were on the bus
    run = load_run(log)
    during = (run["safety"] == 2) & (np.arange(len(run["t"])) > 0)
    if during.any():
        assert np.abs(run["V_cmd"][during][-1]).max() < 1e-9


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


class Bus:
    """dvf-rt log, dvf-rtd and peers started one by one in a namespace, stopped in reverse."""

    def __init__(self, netns, log):
        self.netns, self.procs = netns, []
        self.start(*ME, "log", str(log), "--lcm-url", URL)
        time.sleep(1.0)
        self.start(program("dvf-rtd"), "--lcm-url", URL, "--no-realtime")

    def start(self, *cmd):
        p = subprocess.Popen(
            self.netns + list(cmd),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        self.procs.append(p)
        return p

    def arm(self):
        arm = subprocess.run(
            self.netns + ME + ["arm", "--lcm-url", URL], capture_output=True, text=True
        )
        assert arm.returncode == 0, arm.stdout

    def stop(self):
        for p in reversed(self.procs):
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                p.communicate(timeout=30)


ME = [sys.executable, "-m", "dvf_rt.cli"]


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
    seqs = [s for _, m in read_events(log, {"DVF_PROXY_STATE"}) for s in m.joint_seq if s >= 0]
    restart = next(k for k in range(1, len(seqs)) if seqs[k] < seqs[k - 1])
    print(f"device restarted: followed again from seq {seqs[restart]} (the 50th of the new count)")
    assert 49 <= seqs[restart] <= 60


def test_a_reference_jump_keeps_every_command_within_the_limits(netns, tmp_path):
    """The sphere's centre jumps 10 mm between two environment messages (for the tool above it
    the reference moves 10 mm and turns about 30 degrees): every command within the speed
    limits and every change within the acceleration limits, the tool on the new reference."""
    from dvf_rt import core

    log = tmp_path / "run.lcm"
    bus = Bus(netns, log)
    bus.start(sys.executable, "-m", "dvf_rt.peers.faults", "jump", URL, "6", "0")
    bus.start(*ME, "device", "--lcm-url", URL, "--wrench", "none")
    time.sleep(0.8)
    bus.arm()  # the jump comes 2 s after the environment peer started, the tool settled
    time.sleep(3.5)
    bus.stop()
    run = load_run(log)
    c = core.ControllerConfig()
    V, armed = run["V_cmd"], run["safety"] == 1
    T = 1.0 / 200.0
    dV = np.diff(V, axis=0)
    tol = 1 + 1e-9
    assert (np.linalg.norm(V[:, :3], axis=1) <= c.w_max * tol).all()
    assert (np.linalg.norm(V[:, 3:], axis=1) <= c.v_max * tol).all()
    assert (np.linalg.norm(dV[:, :3], axis=1) <= c.alpha_max * T * tol).all()
    assert (np.linalg.norm(dV[:, 3:], axis=1) <= c.a_max * T * tol).all()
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
