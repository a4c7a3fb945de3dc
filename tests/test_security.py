"""The authenticated bus between real processes over real udpm, in a network namespace: what a
process without the keys (or with the wrong ones) can do to a run of `dvf-rt up`, which is
authenticated by default. The rules themselves, each in simulated time, are in
tests/cpp/test_daemon_core.cpp; the attack table of docs/reliability.md comes from here."""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import HOST_STALL, URL, run_keys_folder, start_up

from dvf_rt import lcmtypes
from dvf_rt.channels import (
    COMMAND_CHANNEL,
    CONFIG_CHANNEL,
    ENVIRONMENT_CHANNEL,
    JOINT_STATE_CHANNEL,
    STATUS_CHANNEL,
)
from dvf_rt.config import Scenario
from dvf_rt.metrics import summary
from dvf_rt.runlog import load_run, read_events, run_summary
from dvf_rt.security import REFUSALS, Signer, Verifier, read_key

ME = [sys.executable, "-m", "dvf_rt.cli"]


def stop(proc) -> str:
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=60)
    return "".join(proc.lines) + out


def test_keys_are_written_owner_only_and_a_readable_one_is_refused(tmp_path):
    done = subprocess.run(
        ME + ["keygen", "--role", "console", str(tmp_path / "c.key")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert stat.S_IMODE((tmp_path / "c.key").stat().st_mode) == 0o600
    assert len(read_key(tmp_path / "c.key")) == 32
    again = subprocess.run(
        ME + ["keygen", "--role", "console", str(tmp_path / "c.key")],
        capture_output=True,
        text=True,
    )
    assert again.returncode == 2 and "--force" in again.stderr
    os.chmod(tmp_path / "c.key", 0o644)
    with pytest.raises(ValueError, match="expected mode 0600"):
        read_key(tmp_path / "c.key")
    arm = subprocess.run(
        ME + ["arm", "--key-file", str(tmp_path / "c.key"), "--lcm-url", "memq://"],
        capture_output=True,
        text=True,
    )
    assert arm.returncode == 2 and "chmod 600" in arm.stderr, arm.stderr
    d = tmp_path / "keys"
    done = subprocess.run(ME + ["keygen", "--deployment", str(d)], capture_output=True, text=True)
    assert done.returncode == 0
    config = d / "daemon.toml"
    os.chmod(d / "device.key", 0o640)
    config.write_text(f'[security]\nkeys = "{d}"\n')
    from dvf_rt.lcm_io import tool_path

    rtd = subprocess.run(
        [str(tool_path("dvf-rtd")), "--config", str(config), "--duration", "0.1"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert rtd.returncode == 2 and "device.key: readable by group or others" in rtd.stderr


def test_a_python_signature_verifies_as_the_daemon_checks_it():
    """The two implementations agree on the trailer: Python signs, Python verifies as the
    daemon's rules say (the C++ side is checked against the Python signer through the running
    daemon below); a copy, another role's key, a flipped byte and an old stamp are refused."""
    key, other = os.urandom(32), os.urandom(32)
    s = Signer("device", key)
    m = s.sign(JOINT_STATE_CHANNEL, b"message")
    v = Verifier("device", key)
    assert v.refusal(JOINT_STATE_CHANNEL, m) is None
    assert v.refusal(JOINT_STATE_CHANNEL, m) == "replayed"
    assert (
        Verifier("device", other).refusal(JOINT_STATE_CHANNEL, s.sign(JOINT_STATE_CHANNEL, b"x"))
        == "bad tag"
    )
    assert v.refusal(ENVIRONMENT_CHANNEL, s.sign(JOINT_STATE_CHANNEL, b"x")) == "bad tag"  # channel
    flipped = bytearray(s.sign(JOINT_STATE_CHANNEL, b"x"))
    flipped[0] ^= 1
    assert v.refusal(JOINT_STATE_CHANNEL, bytes(flipped)) == "bad tag"
    old = s.sign(JOINT_STATE_CHANNEL, b"x", stamp_us=time.time_ns() // 1000 - 5_000_000)
    assert v.refusal(JOINT_STATE_CHANNEL, old) == "stale"
    assert v.refusal(JOINT_STATE_CHANNEL, b"message") == "unsigned"


def test_an_attacker_without_the_keys_cannot_drive_an_armed_run(netns, tmp_path):
    """While `dvf-rt up` runs armed (authenticated by default): forged DISARMs, configurations,
    joint samples and environment states, unsigned, with a wrong key, with the environment's
    key on the other channels, genuine messages with a flipped tag, re-sent at once and a
    second later, and the first seconds of the run played back onto the live bus by
    lcm-logplayer. None is acted on: the daemon stays ARMED with its configuration, every one
    is counted with its reason, and the run's TTE is what a run without attack gives."""
    capture = tmp_path / "capture.lcm"
    logger = subprocess.Popen(
        netns + ["/usr/bin/lcm-logger", f"--lcm-url={URL}", str(capture)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    log = tmp_path / "run.lcm"
    proc = start_up(netns, log, 3600)
    try:
        keys = run_keys_folder(log)
        assert keys and os.path.isdir(keys), keys
        assert str(tmp_path) not in keys  # never beside the log
        time.sleep(1.5)
        logger.send_signal(signal.SIGINT)
        logger.wait(timeout=10)
        disarm = subprocess.run(  # with no key: heard, not obeyed
            netns + ME + ["disarm", "--lcm-url", URL, "--timeout", "1"],
            capture_output=True,
            text=True,
        )
        assert disarm.returncode == 1 and "not disarmed" in disarm.stderr, disarm.stderr
        statuses = [
            s for _, s in read_events(capture, {STATUS_CHANNEL}) if s.component == "dvf-rtd"
        ]
        run_id = statuses[-1].run_id
        attacked_from = time.time()
        attack = subprocess.run(
            netns
            + [sys.executable, "-m", "dvf_rt.peers.attacker", URL, str(run_id)]
            + [os.path.join(keys, "environment.key"), "200", "7"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert attack.returncode == 0, attack.stderr
        sent = json.loads(attack.stdout.strip().splitlines()[-1])
        played = subprocess.run(
            netns + ["/usr/bin/lcm-logplayer", f"--lcm-url={URL}", str(capture)],
            capture_output=True,
            timeout=60,
        )
        assert played.returncode == 0, played.stderr
        attacked_to = time.time()
        time.sleep(1.0)
    finally:
        out = stop(proc)
        if logger.poll() is None:
            logger.send_signal(signal.SIGINT)
            logger.wait(timeout=10)
    assert proc.returncode == 0, out
    assert not os.path.exists(keys), "the run's keys were left behind"
    statuses = [s for _, s in read_events(log, {STATUS_CHANNEL}) if s.component == "dvf-rtd"]
    last = statuses[-1]
    assert last.authenticated == 1 and "open bus" not in last.message
    refused = {ch: dict(zip(REFUSALS, r)) for ch, r in zip(last.channel, last.auth_refused)}
    from dvf_rt.logfile import scan

    replayed_log = {ch: 0 for ch in refused}
    for e in scan(capture).events:
        replayed_log[e.channel] = replayed_log.get(e.channel, 0) + 1
    for channel in (COMMAND_CHANNEL, CONFIG_CHANNEL, JOINT_STATE_CHANNEL, ENVIRONMENT_CHANNEL):
        mine = {k: sent[k][channel] for k in sent}
        print(f"{channel}: sent {mine}, lcm-logplayer {replayed_log[channel]}; refused")
        print(f"  {refused[channel]}")
        r = refused[channel]
        assert sum(r.values()) >= sum(mine.values()) + replayed_log[channel], (channel, r)
        assert r["unsigned"] >= mine["unsigned"] > 0
        assert r["bad tag"] >= mine["wrong key"] + mine["flipped"]
        assert r["wrong role"] >= mine["wrong role"]
        copies = mine["at once"] + mine["1 s later"] + replayed_log[channel]
        assert r["replayed"] + r["stale"] >= copies
    assert sent["at once"][JOINT_STATE_CHANNEL] > 0 and replayed_log[JOINT_STATE_CHANNEL] > 1000
    run = load_run(log)
    utime = np.array([m.utime for m in run["proxy_states"]]) * 1e-6
    window = (utime >= attacked_from) & (utime <= attacked_to)
    assert window.sum() > 200
    # Never disarmed or stopped by a forgery; a HOLD only for a stream gone stale, which a
    # stall of this host (60-130 ms, against the 20 ms joint limit) causes, attack or none.
    st = lcmtypes.status_t
    during = run["safety"][window]
    assert np.isin(during, [st.SAFETY_ARMED, st.SAFETY_HOLD]).all(), np.unique(during)
    held = {s.reason for s in statuses if s.safety == st.SAFETY_HOLD}
    assert all("stale" in why for why in held), held
    assert (during == st.SAFETY_ARMED).mean() > 0.9, (during == st.SAFETY_ARMED).mean()
    assert all(s.config_result == "" for s in statuses), "a forged configuration was judged"
    s = run_summary(run, settle=1.0, stall=HOST_STALL)
    tte = s["TTE"]
    expected = summary(Scenario(duration=5.0, hand="device").run(), settle=1.0)["TTE"]
    print(
        f"TTE under attack {tte * 1e3:.4f} mm, simulate {expected * 1e3:.4f} mm "
        f"({s['stalled_cycles']} cycles of a host stall and the second after each left out)"
    )
    assert np.sqrt(max(tte**2 - expected**2, 0.0)) < 2e-6  # as test_daemon's run without attack


def test_the_enabling_device_holds_the_run_while_released_and_replay_checks_every_tag(
    netns, tmp_path
):
    """`dvf-rt up` on a deployment's persistent keys holds the console's enabling device (its
    daemon has safety.enable_timeout): up stopped (SIGSTOP) for 0.6 s is a released switch,
    the daemon HOLDs with the reason after the timeout and re-arms once up holds it again.
    `dvf-rt status` reports the daemon with its key and nothing with another's. The replay
    reproduces that run bit for bit; with the deployment's keys every tag is checked
    and verifies, with another deployment's keys the run is not authentic (exit 1), without
    keys it says the tags were not checked."""
    from dvf_rt.security import deployment_keys

    keys = deployment_keys(tmp_path / "keys")
    other = deployment_keys(tmp_path / "other")
    config = tmp_path / "up.toml"
    config.write_text(f'[security]\nkeys = "{keys}"\n')
    log = tmp_path / "run.lcm"
    proc = start_up(netns, log, 3600, "--config", str(config))

    def status(key_folder, *flags):
        key = ["--daemon-key-file", str(key_folder / "daemon.key")]
        cmd = ME + ["status", "--once", "--lcm-url", URL, "--timeout", "1", *key, *flags]
        return subprocess.run(netns + cmd, capture_output=True, text=True, timeout=30)

    try:
        time.sleep(1.0)
        # dvf-rt status believes the daemon's signed heartbeat, and only that
        mine, foreign, as_json = status(keys), status(other), status(keys, "--json")
        live = subprocess.Popen(
            netns + ME + ["status", "--lcm-url", URL, "--daemon-key-file", f"{keys}/daemon.key"],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        time.sleep(1.5)
        live.send_signal(signal.SIGINT)
        live_out, _ = live.communicate(timeout=10)
        proc.send_signal(signal.SIGSTOP)
        released = time.time()
        time.sleep(0.6)
        proc.send_signal(signal.SIGCONT)
        time.sleep(1.0)
    finally:
        proc.send_signal(signal.SIGCONT)
        out = stop(proc)
    assert proc.returncode == 0, out
    assert mine.returncode == 0 and ": ARMED (" in mine.stdout, mine.stdout + mine.stderr
    assert "; authenticated" in mine.stdout and "not the daemon's" not in mine.stdout
    assert foreign.returncode == 4 and "dvf-rtd run" not in foreign.stdout, foreign.stdout
    assert "not the daemon's (ignored): " in foreign.stdout and "bad tag" in foreign.stdout
    (daemon,) = json.loads(as_json.stdout)["daemons"]
    assert daemon["safety"] == "ARMED" and daemon["authenticated"], daemon
    assert 0.8 * 200 < daemon["control_rate_hz"] < 1.2 * 200, daemon
    assert 0.8 * 20 < daemon["status_rate_hz"] < 1.2 * 20, daemon
    assert daemon["channels"][JOINT_STATE_CHANNEL]["received"] > 1000, daemon
    # live: a block per refresh until Ctrl-C, then exit 0
    assert live.returncode == 0 and live_out.count("(Ctrl-C ends)") >= 2, live_out
    assert f"dvf-rtd run {daemon['run_id']}: ARMED" in live_out, live_out
    assert "enable_timeout = 0.25" in log.with_suffix(".daemon.toml").read_text()
    statuses = [s for _, s in read_events(log, {STATUS_CHANNEL}) if s.component == "dvf-rtd"]
    holds = [s for s in statuses if s.safety == lcmtypes.status_t.SAFETY_HOLD]
    released_holds = [s for s in holds if s.reason == "enabling device released"]
    # a host stall of 60-130 ms may hold the run too, for its own stale input, and say so
    stalls = {s.reason for s in holds} - {"enabling device released"}
    assert released_holds and all("stale" in r for r in stalls), {s.reason for s in holds}
    if stalls:
        print(f"also held by a host stall: {', '.join(sorted(stalls))}")
    after = released_holds[0].utime * 1e-6 - released
    print(f"HOLD {after * 1e3:.0f} ms after the release (timeout 250 ms, ENABLE every 50 ms)")
    assert 0.25 - 0.05 - 0.01 <= after <= 0.25 + 0.2, after  # a host stall may add to it
    rearmed = [s for s in statuses if s.utime > holds[-1].utime]
    assert rearmed and rearmed[0].safety == lcmtypes.status_t.SAFETY_ARMED, rearmed[:1]

    def replay(*flags):
        return subprocess.run(
            ME + ["replay", str(log), *flags], capture_output=True, text=True, timeout=300
        )

    checked = replay("--keys", str(keys))
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "reproduced bit for bit" in checked.stdout
    n = int(checked.stdout.split("authentic: all ")[1].split()[0])
    assert n > 2 * statuses[-1].cycles, checked.stdout  # its inputs and its records
    untrusted = replay("--keys", str(other))
    assert untrusted.returncode == 1 and "NOT authentic" in untrusted.stdout, untrusted.stdout
    assert f"{n} of {n} tags refused" in untrusted.stdout, untrusted.stdout
    plain = replay()
    assert plain.returncode == 0 and "tags not checked" in plain.stdout, plain.stdout
    (other / "daemon.key").unlink()
    missing = replay("--keys", str(other))
    assert missing.returncode == 2 and "daemon.key" in missing.stderr, missing.stderr


def test_enable_refuses_bad_arguments_with_exit_2():
    for flags, said in ((["--duration", "-1"], "--duration"), (["--period", "0"], "--period")):
        done = subprocess.run(
            ME + ["enable", *flags, "--lcm-url", "memq://"], capture_output=True, text=True
        )
        assert done.returncode == 2 and said in done.stderr, done.stderr


def test_status_refuses_bad_arguments_and_says_when_no_daemon_is_heard():
    def status(*flags):
        cmd = ME + ["status", *flags, "--lcm-url", "memq://"]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=30)

    bad = status("--once", "--timeout", "0")
    assert bad.returncode == 2 and "--timeout" in bad.stderr, bad.stderr
    loose = status("--json")
    assert loose.returncode == 2 and "--json needs --once" in loose.stderr, loose.stderr
    none = status("--once", "--timeout", "0.2")
    assert none.returncode == 4 and "no daemon heard" in none.stderr, none.stderr
    empty = status("--once", "--json", "--timeout", "0.2")
    assert empty.returncode == 4 and json.loads(empty.stdout)["daemons"] == [], empty.stdout
