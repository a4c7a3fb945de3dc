"""Logs of daemon runs: replay through the core, verification of damaged logs, the report."""

from __future__ import annotations

import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import logged_environment_at

from dvf_rt.channels import ENVIRONMENT_CHANNEL, JOINT_STATE_CHANNEL, PROXY_STATE_CHANNEL
from dvf_rt.codes import ARMED
from dvf_rt.logcheck import verify
from dvf_rt.logfile import scan
from dvf_rt.runlog import load_run, run_summary

URL = "udpm://239.255.76.67:7667?ttl=0"
DVF = [sys.executable, "-m", "dvf_rt.cli"]


@pytest.fixture(scope="module")
def runs(module_netns, tmp_path_factory):
    """One dvf-rt up run, recorded by dvf-rt log and, alongside, by Debian's lcm-logger."""
    netns = module_netns
    out = tmp_path_factory.mktemp("runs")
    debian = out / "debian.lcm"
    logger = subprocess.Popen(
        netns + ["/usr/bin/lcm-logger", f"--lcm-url={URL}", str(debian)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    time.sleep(0.5)
    done = subprocess.run(
        netns + DVF + ["up", "--duration", "2.5", "--lcm-url", URL, "--log", str(out / "run.lcm")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    logger.send_signal(signal.SIGINT)
    logger.wait(timeout=10)
    assert done.returncode == 0, done.stdout + done.stderr
    return {"dvf": out / "run.lcm", "debian": debian}


def cli(*args):
    return subprocess.run(DVF + list(args), capture_output=True, text=True, timeout=120)


def test_replay_reproduces_the_daemon_bit_for_bit(runs):
    from conftest import assert_replayed_whole

    from dvf_rt.replay import replay

    done = cli("replay", str(runs["dvf"]))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "recorded in run.lcm.json" in done.stdout and "reproduced bit for bit" in done.stdout
    assert "not the whole log" not in done.stdout
    assert_replayed_whole(runs["dvf"], replay(runs["dvf"]), at_least=400)


def test_a_log_written_by_debians_lcm_logger_replays(runs):
    assert scan(runs["debian"]).damage is None
    done = cli("replay", str(runs["debian"]))
    assert "no daemon configuration recorded" in done.stdout  # what it could not check
    assert done.returncode == 0, done.stdout + done.stderr
    verified = cli("log", "verify", str(runs["debian"]))
    # intact; complete unless Debian's logger (its own queue) lost a message, which it says
    assert verified.returncode in (0, 3) and "no manifest" in verified.stdout, verified.stdout
    assert (verified.returncode == 3) == ("INCOMPLETE" in verified.stdout), verified.stdout


def mutate(src: Path, dst: Path, how: str, k: int) -> int:
    """A copy of src damaged at event k; returns that event's byte offset."""
    raw = bytearray(src.read_bytes())
    event = scan(src).events[k]
    o = event.offset
    if how == "truncate":
        raw = raw[: o + 10]
    elif how == "sync":
        raw[o] ^= 0xFF
    elif how == "length":
        raw[o + 24 : o + 28] = (1 << 30).to_bytes(4, "big")
    elif how == "payload":  # the message's fingerprint: it no longer decodes
        start = o + 28 + len(event.channel)
        raw[start] ^= 0xFF
    dst.write_bytes(bytes(raw))
    shutil.copy(str(src) + ".json", str(dst) + ".json")
    return o


@pytest.mark.parametrize("how", ["truncate", "sync", "length", "payload"])
def test_each_kind_of_damage_is_found_where_it_starts(runs, tmp_path, how):
    src = runs["dvf"]
    events = scan(src).events
    k = next(
        i for i in range(len(events) // 2, len(events)) if events[i].channel == PROXY_STATE_CHANNEL
    )
    bad = tmp_path / "bad.lcm"
    offset = mutate(src, bad, how, k)
    r = verify(bad)
    assert not r["intact"]
    if how == "payload":
        assert r["undecodable"] == [(k, offset, PROXY_STATE_CHANNEL)]
    else:
        assert (r["damage_offset"], r["damage_event"]) == (offset, k), r
        assert r["events"] == k  # every event before it is kept
    assert any("sha256" in p for p in r["manifest"])
    done = cli("log", "verify", str(bad))
    assert done.returncode == 1
    assert (f"byte {offset}" in done.stdout) and ("NOT intact" in done.stdout)
    # replay keeps what is intact and says what was lost
    replayed = cli("replay", str(bad))
    assert replayed.returncode == 0, replayed.stdout + replayed.stderr
    if how != "payload":
        assert f"damaged at byte {offset} (event {k})" in replayed.stdout
    else:
        assert "is not in the log" in replayed.stdout


def test_the_view_of_a_log_draws_the_sphere_each_cycle_used(runs):
    from dvf_rt.view import frames_from_log

    run = load_run(runs["dvf"])
    frames = frames_from_log(run)
    used = [k for k, m in enumerate(run["proxy_states"]) if m.env_seq[0] >= 0]
    assert len(used) > len(run["t"]) // 2  # the environment peer starts with the daemon
    for k in used:
        params = logged_environment_at(run, run["proxy_states"][k])
        np.testing.assert_allclose(frames["center"][k], params[:3], rtol=0, atol=1e-12)
        assert frames["radius"][k] == pytest.approx(params[3], rel=1e-12)


def test_report_metrics_agree_with_numpy(runs):
    run = load_run(runs["dvf"])
    s = run_summary(run, settle=1.0)
    # independent: the sphere's reference in closed form from the logged states
    # the cycles armed without a break for at least 1 s (a HOLD, e.g. after a host stall,
    # restarts the count)
    armed = run["safety"] == ARMED
    keep = np.zeros(len(armed), bool)
    stretch_start = None
    for k, a in enumerate(armed):
        stretch_start = (run["t"][k] if stretch_start is None else stretch_start) if a else None
        keep[k] = a and run["t"][k] - stretch_start >= 1.0
    e_p, V_C, F = [], [], []
    for k in np.flatnonzero(keep):
        m = run["proxy_states"][k]
        params = logged_environment_at(run, m)
        c, r = params[:3], params[3]
        p = np.array(m.p_WT)
        e_p.append(abs(np.linalg.norm(p - c) - r))
        V_C.append(np.add(m.V_adm_T, m.V_fb_T))
        F.append(m.F_T)
    V_C, F = np.array(V_C), np.array(F)
    assert s["TTE"] == pytest.approx(np.sqrt(np.mean(np.square(e_p))), rel=1e-9)

    def corr(a, b):
        a, b = a - a.mean(0), b - b.mean(0)
        return np.sum(a * b) / np.sqrt(np.sum(a * a) * np.sum(b * b))

    assert s["TFI"] == pytest.approx(corr(V_C[:, 3:], F[:, 3:]), rel=1e-12)
    done = cli("report", str(runs["dvf"]))
    assert done.returncode == 0 and f"TTE {s['TTE'] * 1e3:.4f} mm" in done.stdout
    assert "Table 5" in done.stdout and "settling time" in done.stdout
    # report's figure is its own: Table 5 as a heat map beside the errors, not up's plot
    from PIL import Image

    png = runs["dvf"].with_suffix(".report.png")
    assert f"wrote {png}" in done.stdout
    with Image.open(png) as report, Image.open(runs["dvf"].with_suffix(".png")) as up:
        assert report.size != up.size, (report.size, up.size)
        right = np.asarray(report.convert("RGB"))[:, report.size[0] * 2 // 3 :].astype(int)
    red = (right[..., 0] > 170) & (right[..., 1] < 110) & (right[..., 2] < 110)
    blue = (right[..., 2] > 170) & (right[..., 0] < 110) & (right[..., 1] < 140)
    assert red.sum() > 200 and blue.sum() > 200, (red.sum(), blue.sum())


def test_a_log_is_shown_in_3d_with_its_beating_sphere(runs, tmp_path):
    from PIL import Image

    gif = tmp_path / "run.gif"
    done = cli("view", str(runs["dvf"]), "--gif", str(gif), "--fps", "5", "--speed", "4")
    assert done.returncode == 0, done.stdout + done.stderr
    with Image.open(gif) as im:
        assert im.n_frames >= 3 and im.size[0] > 300


def test_randomly_mutated_logs_never_crash_verify_or_replay(runs, tmp_path, full_counts):
    """Seeded random damage anywhere in a log (flipped bytes, a cut, a chunk removed or noise
    inserted): `log verify` and `replay` answer with exit 0 or 1 and a message, never a crash,
    a signal or a traceback. Fast: 20 logs; full: 200."""
    rng = np.random.default_rng(11)
    src = runs["dvf"]
    raw0 = src.read_bytes()
    n = 200 if full_counts else 20
    for k in range(n):
        raw = bytearray(raw0)
        how = k % 4
        at = int(rng.integers(0, len(raw)))
        if how == 0:
            for i in rng.integers(0, len(raw), size=int(rng.integers(1, 20))):
                raw[i] ^= int(rng.integers(1, 256))
        elif how == 1:
            raw = raw[:at]
        elif how == 2:
            raw[at : at + int(rng.integers(1, 5000))] = b""
        else:
            raw[at:at] = rng.bytes(int(rng.integers(1, 5000)))
        bad = tmp_path / f"m{k}.lcm"
        bad.write_bytes(bytes(raw))
        shutil.copy(str(src) + ".json", str(bad) + ".json")
        for args in (("log", "verify", str(bad)), ("replay", str(bad))):
            done = cli(*args)
            said = done.stdout + done.stderr
            assert done.returncode in (0, 1), (k, args, done.returncode, said[-800:])
            assert "Traceback" not in said, (k, args, said[-2000:])
        bad.unlink()
    print(f"{n} mutated logs: verify and replay answered every one")


@pytest.mark.parametrize("how", ["signal", "exit code"])
def test_a_replay_that_crashes_is_its_own_outcome_not_a_log_that_differs(
    tmp_path, monkeypatch, capsys, how
):
    """dvf-rt-replay killed by a signal (or ending with an exit code it does not have) is a
    fault of the replay: `dvf-rt replay` exits 3 and names it; exit 1 is kept for a log that is
    not reproduced or cannot be replayed."""
    import dvf_rt.replay
    from dvf_rt.cli import main

    tool = tmp_path / "dvf-rt-replay"
    tool.write_text("#!/bin/sh\n" + ("kill -SEGV $$\n" if how == "signal" else "exit 7\n"))
    tool.chmod(0o755)
    monkeypatch.setattr(dvf_rt.replay, "tool_path", lambda name: tool)
    log = tmp_path / "run.lcm"
    log.write_bytes(b"")
    assert main(["replay", str(log)]) == 3
    said = capsys.readouterr().err
    assert "CRASHED" in said
    assert ("killed by SIGSEGV" if how == "signal" else "exited with 7") in said, said


def test_a_joint_sample_the_logger_lost_stops_the_replay_there_checked_so_far(runs, tmp_path):
    """A joint sample the daemon used but the logger never got (UDP loss under a host stall):
    the replay feeds and compares every cycle before it, says which sample is missing and
    where, and exits 0 if those matched."""
    import lcm

    from dvf_rt.lcmtypes import joint_state_t, proxy_state_t

    events = list(lcm.EventLog(str(runs["dvf"]), "r"))
    used = [
        s
        for e in events
        if e.channel == PROXY_STATE_CHANNEL
        for s in proxy_state_t.decode(e.data).joint_seq
        if s >= 0
    ]
    lost = used[len(used) // 2]
    log = tmp_path / "lost.lcm"
    out = lcm.EventLog(str(log), "w", overwrite=True)
    for e in events:
        if e.channel == JOINT_STATE_CHANNEL and joint_state_t.decode(e.data).seq == lost:
            continue
        out.write_event(e.timestamp, e.channel, e.data)
    out.close()
    shutil.copy(runs["dvf"].with_suffix(".lcm.json"), log.with_suffix(".lcm.json"))
    done = cli("replay", str(log))
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"joint_state message seq {lost}" in done.stdout, done.stdout
    assert "lost before the logger" in done.stdout
    assert "reproduced bit for bit over those" in done.stdout and "not the whole log" in done.stdout
    from dvf_rt.replay import replay

    result = replay(log)
    assert 0 < result["cycles"] < result["recorded_cycles"], result
    assert result["max_diff"] == dict.fromkeys(result["max_diff"], 0.0), result


def test_log_verify_says_a_log_missing_messages_by_seq_is_incomplete(runs, tmp_path):
    """A run's own log is intact and complete (exit 0: the console's requests and its enabling
    device number their messages apart, and count as two senders); the same log without
    three joint samples, its manifest rewritten to match, is intact but incomplete (exit 3)."""
    import hashlib
    import json

    import lcm

    from dvf_rt.lcmtypes import joint_state_t

    whole = cli("log", "verify", str(runs["dvf"]))
    assert whole.returncode == 0 and whole.stdout.endswith("  intact\n"), whole.stdout
    events = list(lcm.EventLog(str(runs["dvf"]), "r"))
    seqs = [joint_state_t.decode(e.data).seq for e in events if e.channel == JOINT_STATE_CHANNEL]
    lost = {seqs[len(seqs) // 3], seqs[len(seqs) // 2], seqs[len(seqs) // 2 + 1]}
    log = tmp_path / "gaps.lcm"
    out = lcm.EventLog(str(log), "w", overwrite=True)
    for e in events:
        if e.channel == JOINT_STATE_CHANNEL and joint_state_t.decode(e.data).seq in lost:
            continue
        out.write_event(e.timestamp, e.channel, e.data)
    out.close()
    manifest = json.loads(runs["dvf"].with_suffix(".lcm.json").read_text())
    manifest["sha256"] = hashlib.sha256(log.read_bytes()).hexdigest()
    manifest["channels"][JOINT_STATE_CHANNEL]["count"] -= len(lost)
    log.with_suffix(".lcm.json").write_text(json.dumps(manifest))
    assert verify(log)["intact"] and verify(log)["seq_gaps"] == {JOINT_STATE_CHANNEL: 3}
    done = cli("log", "verify", str(log))
    assert done.returncode == 3, done.stdout
    assert "DVF_JOINT_STATE: 3 messages missing by seq" in done.stdout
    assert "intact but INCOMPLETE: 3 messages missing by seq" in done.stdout


@pytest.mark.parametrize("where", ["venv", "debian"])
def test_either_lcm_logger_first_on_path_records_with_the_url_form_the_docs_use(
    netns, tmp_path, where
):
    """docs/logs.md's `lcm-logger --lcm-url=URL LOG` with PyPI lcm's logger (first on PATH in
    the venv) and with Debian's: each records the bus from its first message on, and the log
    verifies."""
    from dvf_rt.lcmtypes import joint_state_t

    logger = (
        Path(sys.executable).parent / "lcm-logger" if where == "venv" else "/usr/bin/lcm-logger"
    )
    log = tmp_path / "run.lcm"
    recorder = subprocess.Popen(
        netns + [str(logger), f"--lcm-url={URL}", str(log)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(0.5)
    device = subprocess.run(
        netns + DVF + ["device", "--duration", "0.5", "--lcm-url", URL],
        capture_output=True,
        text=True,
        timeout=60,
    )
    time.sleep(0.3)  # what is still in flight
    recorder.send_signal(signal.SIGINT)
    _, err = recorder.communicate(timeout=10)
    assert device.returncode == 0, device.stdout + device.stderr
    sent = int(re.search(r"sent (\d+) joint samples", device.stdout).group(1))
    events = [e for e in scan(log).events if e.channel == JOINT_STATE_CHANNEL]
    seqs = [joint_state_t.decode(e.data).seq for e in events]
    assert sent > 200 and seqs == list(range(len(seqs))), (where, sent, err)
    # PyPI lcm 1.5.3's logger writes to disk every --flush-interval (100 ms) and loses what
    # it had not written when SIGINT stops it (docs/logs.md says so); Debian's loses nothing
    lost = sent - len(seqs)
    assert lost == 0 if where == "debian" else 0 <= lost <= 0.1 * 1000, (where, sent, lost)
    assert cli("log", "verify", str(log)).returncode in (0, 3)  # intact (no manifest)


def lcm_units(type_name: str) -> dict[str, list[str]]:
    """field -> its units, as the comment in lcm_types/TYPE.lcm gives them ("[rad/s, m/s]":
    two, the first for the rotation half)."""
    import re

    text = (Path(__file__).parents[1] / "lcm_types" / f"{type_name}.lcm").read_text()
    found = re.findall(r"^\s*\w+\s+(\w+)(?:\[\w+\])?;\s*//\s*\[([^\]]*)\]", text, re.M)
    return {field: [u.strip() for u in units.split(",")] for field, units in found}


def test_export_writes_a_table_per_stream_that_an_independent_reader_agrees_with(runs, tmp_path):
    """dvf-rt export: proxy_state, status, environment and joint_state tables, as CSV and as
    Parquet, against the log read with lcm.EventLog and the generated decoders; every column's
    unit as the message type's own comment gives it; nothing overwritten without --force."""
    import lcm
    import pandas as pd

    from dvf_rt.lcmtypes import environment_t, joint_state_t, proxy_state_t

    log = runs["dvf"]
    done = cli("export", str(log), "--out", str(tmp_path / "csv"))
    assert done.returncode == 0, done.stdout + done.stderr
    csv = {p.stem: pd.read_csv(p) for p in (tmp_path / "csv").glob("*.csv")}
    assert set(csv) == {"proxy_state", "status", "environment", "joint_state"}, set(csv)
    done = cli("export", str(log), "--format", "parquet", "--out", str(tmp_path / "pq"))
    assert done.returncode == 0, done.stdout + done.stderr
    for name, frame in csv.items():
        pq = pd.read_parquet(tmp_path / "pq" / f"{name}.parquet")
        pd.testing.assert_frame_equal(frame, pq, check_dtype=False)
    again = cli("export", str(log), "--out", str(tmp_path / "csv"))
    assert again.returncode == 2 and "--force" in again.stderr
    # the oracle: every message of each stream, decoded here
    decoded = {PROXY_STATE_CHANNEL: [], JOINT_STATE_CHANNEL: [], ENVIRONMENT_CHANNEL: []}
    types = {PROXY_STATE_CHANNEL: proxy_state_t, JOINT_STATE_CHANNEL: joint_state_t}
    types[ENVIRONMENT_CHANNEL] = environment_t
    for e in lcm.EventLog(str(log), "r"):
        if e.channel in types:
            decoded[e.channel].append(types[e.channel].decode(e.data))
    proxies, joints, envs = (decoded[c] for c in decoded)
    p = csv["proxy_state"]
    assert len(p) == len(proxies) and list(p["seq [-]"]) == [m.seq for m in proxies]
    k = len(proxies) // 2
    assert p["V_cmd_T_vy [m/s]"][k] == proxies[k].V_cmd_T[4]  # exact through the CSV
    assert p["F_T_mz [N m]"][k] == proxies[k].F_T[2] and p["e_r [rad]"][k] == proxies[k].e_r
    assert p["quat_WT_w [-]"][k] == proxies[k].quat_WT[0]
    j = csv["joint_state"]
    assert len(j) == len(joints) and j["position_5 [rad]"][k] == joints[k].position[5]
    env = csv["environment"]
    assert len(env) == len(envs) and env["radius [m]"][k] == envs[k].params[3]
    assert env["dradius [m/s]"][k] == envs[k].dparams[3]
    assert env["ddradius [m/s^2]"][k] == envs[k].ddparams[3]
    # units as the message types' comments say them
    for name, type_name in [
        ("proxy_state", "proxy_state_t"),
        ("status", "status_t"),
        ("joint_state", "joint_state_t"),
    ]:
        units = lcm_units(type_name)
        for column in csv[name].columns:
            field, unit = column[:-1].split(" [")
            base = field if field in units else field.rsplit("_", 1)[0]
            if base not in units:  # position_3, velocity_0: an array's entries
                base = field.rsplit("_", 1)[0]
            said = units[base]
            if len(said) == 2:  # the rotation half first: wx wy wz / mx my mz
                said = [said[0] if field[-2] in "wm" else said[1]]
            assert unit in said, (name, column, said)


def test_nothing_is_written_over_without_force(runs, tmp_path):
    """`dvf-rt log EXISTING` (verify forgotten) and `dvf-rt up --log EXISTING` refuse before
    anything starts, the file untouched; `up` without --log makes a folder of its own per run."""
    from dvf_rt.cli.up import run_folder

    log = tmp_path / "kept.lcm"
    log.write_bytes(runs["dvf"].read_bytes())
    before = log.read_bytes()
    done = cli("log", str(log), "--duration", "1")
    assert done.returncode == 2, done.stdout + done.stderr
    assert "exists" in done.stderr and "--force" in done.stderr and "verify" in done.stderr
    done = cli("up", "--log", str(log), "--duration", "1")
    assert done.returncode == 2 and "--force" in done.stderr, done.stdout + done.stderr
    assert log.read_bytes() == before
    folders = [run_folder(tmp_path / "out") for _ in range(3)]
    assert len(set(folders)) == 3 and all(
        f.is_dir() and f.parent == tmp_path / "out" for f in folders
    )


def test_a_stall_restarts_the_settle_count_only_when_asked():
    """run_summary over a synthetic run at 200 Hz: ARMED throughout, e_p 1 mm for 0.2 s after a
    host stall at 2 s (a tick woken 80 ms late), 1 um elsewhere. Without `stall` the transient
    is in the TTE; with it, the second after the stall is left out and counted."""
    t = np.arange(0.0, 5.0, 0.005)
    e_p = np.where((t >= 2.0) & (t < 2.2), 1e-3, 1e-6)
    n = len(t)
    run = {
        "t": t,
        "safety": np.ones(n, int),
        "e_p": e_p,
        "e_r": np.zeros(n),
        "V_adm": np.zeros((n, 6)),
        "V_fb": np.zeros((n, 6)),
        "F_T": np.ones((n, 6)),
        "wake_max": np.where(np.isclose(t, 2.0), 0.08, 2e-5),
        "statuses": [],
    }
    plain, aware = run_summary(run, settle=1.0), run_summary(run, settle=1.0, stall=5e-3)
    assert plain["TTE"] > 1e-4 and plain["stalled_cycles"] == 0, plain
    assert aware["TTE"] == pytest.approx(1e-6) and aware["stalled_cycles"] == 1, aware
    assert aware["samples"] == plain["samples"] - 201  # the stalled cycle and the second after
