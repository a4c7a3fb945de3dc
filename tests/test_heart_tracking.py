"""The heart as it is seen, through the daemon (issue 25): dvf-rt env --observe (the imaging
peer), dvf-rt track and dvf-rtd over real udpm between real processes, each run in a network
namespace of its own. The tool follows the true surface; a stalled pipeline is distrusted and
held or retracted from; a killed imaging peer is said in the tracker's confidence."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
from conftest import URL, assert_replayed_whole, holds_beyond_stalls

from dvf_rt.channels import ENVIRONMENT_CHANNEL, OBSERVATION_CHANNEL, STATUS_CHANNEL
from dvf_rt.codes import ARMED, HOLD
from dvf_rt.replay import replay
from dvf_rt.runlog import load_run, read_events, run_summary
from dvf_rt.tracking import tracker as T


def up_observed(netns, tmp_path, duration, config=None, name="run"):
    log = tmp_path / f"{name}.lcm"
    cmd = [sys.executable, "-m", "dvf_rt.cli", "up", "--observe", "ultrasound", "--log", str(log)]
    cmd += ["--duration", str(duration), "--lcm-url", URL, "--settle", "4"]
    if config is not None:
        path = tmp_path / f"{name}.toml"
        path.write_text(config)
        cmd += ["--config", str(path)]
    done = subprocess.run(netns + cmd, capture_output=True, text=True, timeout=duration + 120)
    return done, log


def steps(log):
    """(utime, safety, reason) of each change of the daemon's published state."""
    out = []
    for _, s in read_events(log, {STATUS_CHANNEL}):
        if s.component == "dvf-rtd" and (not out or out[-1][1:] != (s.safety, s.reason)):
            out.append((s.utime, s.safety, s.reason))
    print("\n".join(f"{(u - out[0][0]) / 1e6:7.3f} s {a} {r}" for u, a, r in out))
    return out


def test_the_tool_follows_the_true_heart_seen_by_ultrasound_and_replays(netns, tmp_path):
    """dvf-rt up --observe ultrasound: ARMED throughout once the tracker is warm (but for a host
    stall's HOLD), the tool's TTE against the imaging peer's true surface within 0.5 mm (issue
    25's goal is 0.4 mm: docs/experiments/tracking.md measures it on 30 s; this run is 8 s on a
    shared host), the frames and the truth in the log, the run replayed whole."""
    done, log = up_observed(netns, tmp_path, 8)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "arm: ARMED" in done.stdout
    steps(log)
    run = load_run(log)
    s = run_summary(run, settle=4.0)
    print(f"TTE against the true surface {s['TTE_true'] * 1e3:.3f} mm (own {s['TTE'] * 1e3:.4f})")
    assert holds_beyond_stalls(run) == []
    assert s["TTE_true"] <= 0.5e-3
    assert s["TTE"] < 0.05e-3  # the daemon follows the tracker's surface closely
    frames = sum(1 for _ in read_events(log, {OBSERVATION_CHANNEL}))
    assert frames > 28 * 8
    assert_replayed_whole(log, replay(log), at_least=1000)


STALL = """
[peers.env]
pause = [[7.0, 1.0]]
"""


def test_a_stalled_imaging_pipeline_is_distrusted_held_or_retracted_from(netns, tmp_path):
    """The imaging peer sends no frame for 1 s at 7 s of its time (the ECG goes on): the
    tracker says frames_lost, which dvf-rtd distrusts. HOLD, then ARMED once frames come again
    and the tracker trusts itself; with safety.environment_stale_action = "retract", no HOLD:
    the tool backs off from the last surface to the stand-off and comes back."""
    done, log = up_observed(netns, tmp_path, 9, STALL)
    assert done.returncode == 0, done.stdout + done.stderr
    reasons = [(a, r) for _, a, r in steps(log)]
    held = reasons.index((HOLD, "environment distrusted (its sigma or confidence): stale"))
    assert (ARMED, "inputs fresh again") in reasons[held:]
    flags = [m.confidence for _, m in read_events(log, {ENVIRONMENT_CHANNEL})]
    assert any(f & T.FRAMES_LOST for f in flags)

    retract = STALL + '\n[safety]\nenvironment_stale_action = "retract"\n'
    done, log = up_observed(netns, tmp_path, 9, retract, name="retract")
    assert done.returncode == 0, done.stdout + done.stderr
    out = steps(log)
    reasons = [(a, r) for _, a, r in out]
    assert all(a != HOLD for a, _ in reasons[reasons.index((ARMED, "armed on request")) :])
    i = reasons.index((ARMED, "environment stale: retracting to the stand-off"))
    assert (ARMED, "environment fresh: reference live again") in reasons[i:]
    run = load_run(log)
    t0 = 1e-6 * out[i][0]
    utime = np.array([m.utime for m in run["proxy_states"]]) * 1e-6
    during = (utime > t0 + 0.4) & (utime < t0 + 0.9)
    # off the true surface by the stand-off less the motion since (12 mm; at most ~9 mm)
    assert np.nanmin(run["e_true"][during]) > 0.003


def test_a_killed_imaging_peer_is_said_in_the_trackers_confidence(netns, tmp_path):
    """dvf-rt env --observe and dvf-rt track alone, the imaging peer killed (SIGKILL) once
    the tracker is warm: the tracker goes on publishing at its rate, its states flagged
    frames_lost within its frames_lost of the last frame, and no_ecg after ecg_lost."""
    log = tmp_path / "bus.lcm"
    me = [sys.executable, "-m", "dvf_rt.cli"]
    url = ["--lcm-url", URL]
    logger = subprocess.Popen(
        netns + me + ["log", str(log), *url], stdout=subprocess.PIPE, text=True
    )
    imaging = subprocess.Popen(
        netns + me + ["env", "--kind", "heart", "--observe", "ultrasound", *url],
        stdout=subprocess.PIPE,
        text=True,
    )
    track = subprocess.Popen(netns + me + ["track", *url], stdout=subprocess.PIPE, text=True)
    try:
        for line in track.stdout:  # ready: the forecast is warm
            if "ready" in line:
                break
        time.sleep(1.0)
        imaging.send_signal(signal.SIGKILL)
        imaging.wait(10)
        time.sleep(4.0)
        assert track.poll() is None  # still running
    finally:
        for p in (track, logger, imaging):
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                p.wait(10)
    frames = [m.utime for _, m in read_events(log, {OBSERVATION_CHANNEL})]
    states = [(m.utime, m.confidence) for _, m in read_events(log, {ENVIRONMENT_CHANNEL})]
    t = np.array([u for u, _ in states]) * 1e-6
    flags = np.array([f for _, f in states])
    last = frames[-1] * 1e-6
    c = T.TrackerConfig()
    after = t > last + c.frames_lost + 0.05
    assert after.sum() > 3000  # ~1 kHz for the 4 s after the kill
    assert np.all(flags[after] & T.FRAMES_LOST)
    assert not np.any(flags[(t > last - 1.0) & (t < last)] & T.FRAMES_LOST)
    assert np.all(flags[t > last + c.ecg_lost + 0.05] & T.NO_ECG)
