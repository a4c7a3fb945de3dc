"""System rows: the daemon's wake-up latency against cyclictest, the end-to-end latency over
udpm against a bare LCM round trip, the daemon's compute time with authentication on against
off, replay speed, resident memory over a long run, and the parallel speed-up of the Fig. 5
sweep. Real processes, real LCM; as root each measurement runs
in a network namespace of its own (multicast routed on lo), so its traffic meets no other's.

`python -m dvf_rt.bench.system wake|e2e|auth ...` is the part that runs inside the namespace."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from .. import core, netns
from ..affinity import keep_off_cpu
from ..channels import JOINT_STATE_CHANNEL, PROXY_STATE_CHANNEL, STATUS_CHANNEL
from ..lcm_io import DEFAULT_URL, subscribe, tool_path

PCTS = (50, 99, 99.9, 100)


def program(name: str) -> str:
    """dvf-rtd or dvf-rt: beside this Python (its venv's scripts) or on PATH."""
    here = Path(sys.executable).parent / name
    return str(here) if here.exists() else name


def quantiles_us(x_s) -> list[float]:
    """p50, p99, p99.9 and max in microseconds."""
    return [float(v) for v in np.percentile(np.asarray(x_s) * 1e6, PCTS)]


def _inside(prefix: list[str], *args: str, timeout: float) -> dict:
    cmd = prefix + [sys.executable, "-m", "dvf_rt.bench.system", *args]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def rt_cpu() -> int:
    """The CPU both the daemon's real-time thread and cyclictest's are pinned to: the last."""
    return (os.cpu_count() or 1) - 1


def _daemon(rate: float, seconds: float, realtime: bool) -> subprocess.Popen:
    cmd = [program("dvf-rtd"), "--duration", str(seconds), "--set", f"timing.haptic_rate={rate}"]
    cmd += ["--set", f"realtime.cpu={rt_cpu()}"]
    if not realtime:
        cmd.append("--no-realtime")
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


# ---- inside the namespace ---------------------------------------------------------------


def _collect_wake(rate: float, seconds: float, realtime: bool) -> dict:
    import lcm

    from ..lcmtypes import proxy_state_t

    lc = lcm.LCM(DEFAULT_URL)
    wake: list[float] = []

    def on_state(ch, data):
        m = proxy_state_t.decode(data)
        # wake-ups only, as cyclictest counts them: the ticks run at once to catch up an
        # overrun did not sleep (cyclictest skips the periods it missed)
        wake.extend(w for w, slept in zip(m.wake, m.slept) if slept)

    subscribe(lc, PROXY_STATE_CHANNEL, on_state)
    d = _daemon(rate, seconds + 1.0, realtime)
    keep_off_cpu(rt_cpu())  # cyclictest runs alone there; the daemon's real-time thread must too
    end = time.monotonic() + seconds + 3.0
    while d.poll() is None and time.monotonic() < end:
        lc.handle_timeout(100)
    d.wait(timeout=10)
    skip = int(rate * 0.5)  # the start-up half second
    return {"wake_s": wake[skip:], "stderr": d.stderr.read()[-500:]}


def _round_trips(lc, publish, channel: str, expect, rate: float, seconds: float) -> list[float]:
    """publish(k) at `rate` for `seconds`; expect(data) of a reply on `channel` gives the k it
    answers. Returns the round-trip times [s]."""
    sent: dict[int, float] = {}
    lat: list[float] = []

    def on_reply(ch, data):
        now = time.monotonic()
        for s in expect(data):
            if s in sent:
                lat.append(now - sent.pop(s))

    lc.subscribe(channel, on_reply)
    period, n = 1.0 / rate, int(rate * seconds)
    t0 = time.monotonic()
    for k in range(n):
        while True:
            left = t0 + k * period - time.monotonic()
            if left <= 0:
                break
            lc.handle_timeout(max(1, int(left * 1e3)))
        sent[k] = time.monotonic()
        publish(k)
    end = time.monotonic() + 0.1
    while time.monotonic() < end:
        lc.handle_timeout(10)
    return lat


def _collect_e2e(seconds: float) -> dict:
    import lcm

    from ..lcmtypes import proxy_state_t
    from ..peers.device import joint_message

    q = np.array([0.0, 0.7, -1.0, 0.0, 0.5, 0.0])
    request = joint_message(q, 0, 0).encode()
    reply = proxy_state_t()
    reply.num_ticks = 5
    for f in ("joint_seq", "t_joint", "env_seq", "t_env", "config_seq", "hold", "wake", "slept"):
        setattr(reply, f, [0] * 5)
    sizes = (len(request), len(reply.encode()))

    # The bare round trip: the C++ pong answers each request with a proxy_state_t-sized reply;
    # then the same pong answering once per control period, as the daemon does.
    bare = _pong_round_trips(request, sizes[1], 0, seconds)
    period_us = int(round(1e6 / core.RtCycle.DEFAULTS["control_rate"]))
    batched = _pong_round_trips(request, sizes[1], period_us, seconds)

    # The daemon: a joint sample out, the proxy state that used it back.
    d = _daemon(1000.0, seconds + 2.0, True)
    time.sleep(0.5)
    lc2 = lcm.LCM(DEFAULT_URL)

    def daemon_seqs(data):
        return [s for s in proxy_state_t.decode(data).joint_seq if s >= 0]

    def sample(k):
        lc2.publish(JOINT_STATE_CHANNEL, joint_message(q, k, int(time.time() * 1e6)).encode())

    e2e = _round_trips(lc2, sample, PROXY_STATE_CHANNEL, daemon_seqs, 1000.0, seconds)
    d.terminate()
    d.wait(timeout=10)
    return {
        "bare_s": bare,
        "batched_s": batched,
        "e2e_s": e2e,
        "sizes": sizes,
        "period_us": period_us,
    }


def _pong_round_trips(request: bytes, size: int, period_us: int, seconds: float) -> list[float]:
    """Round trips [s] at 1 kHz through dvf-rt-lcm pong: answered at once (period_us 0) or
    once per period_us, each answer carrying the requests it answers."""
    import lcm

    name = f"BENCH_{period_us}"
    pong = subprocess.Popen(
        [str(tool_path()), "pong", DEFAULT_URL, name + "_REQUEST", name + "_REPLY", str(size)]
        + [str(int(1000 * seconds) + 10), "3000", str(period_us)],
        stdout=subprocess.PIPE,
        text=True,
    )
    pong.stdout.readline()
    lc = lcm.LCM(DEFAULT_URL)
    body = bytearray(request)

    def answered(data):
        if period_us == 0:
            return [int.from_bytes(data[:8], "little")]
        k = int.from_bytes(data[:8], "little")
        return [int.from_bytes(data[8 * i : 8 * i + 8], "little") for i in range(1, k + 1)]

    def ping(k):
        body[:8] = k.to_bytes(8, "little")
        lc.publish(name + "_REQUEST", bytes(body))

    out = _round_trips(lc, ping, name + "_REPLY", answered, 1000.0, seconds)
    pong.kill()
    pong.wait()
    return out


def _collect_auth(seconds: float, signed: bool) -> dict:
    """`dvf-rt up` (authenticated, its default, or on an open bus): the daemon's compute time
    per status window while armed."""
    import lcm

    from ..lcmtypes import status_t

    lc = lcm.LCM(DEFAULT_URL)
    p50: list[float] = []
    p99: list[float] = []
    window: list[float] = []
    flags: set[int] = set()

    def on_status(ch, data):
        s = status_t.decode(data)  # a trailer after the message is ignored (docs/security.md)
        if s.run_id != 0 and s.safety == status_t.SAFETY_ARMED:
            p50.append(s.compute_p50)
            p99.append(s.compute_p99)
            window.append(s.window)
            flags.add(s.authenticated)

    subscribe(lc, STATUS_CHANNEL, on_status)
    with tempfile.TemporaryDirectory() as d:
        cmd = [program("dvf-rt"), "up", "--duration", str(seconds), "--out", d]
        if not signed:
            conf = Path(d) / "open.toml"
            conf.write_text('[security]\nkeys = ""  # an open bus\n')
            cmd += ["--config", str(conf)]
        up = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        while up.poll() is None:
            lc.handle_timeout(100)
        err = up.stderr.read()
    if up.returncode != 0:
        raise RuntimeError(f"dvf-rt up failed (exit {up.returncode}):\n{err[-1000:]}")
    return {"p50_s": p50, "p99_s": p99, "window_s": window, "authenticated": sorted(flags)}


# ---- the rows ----------------------------------------------------------------------------


def _cyclictest(rate: float, seconds: float, realtime: bool) -> list[float] | None:
    if shutil.which("cyclictest") is None:
        return None
    loops = int(rate * seconds)
    cmd = ["cyclictest", "-q", "-t1", f"-a{rt_cpu()}", f"-i{int(1e6 / rate)}", f"-l{loops}", "-v"]
    if realtime:
        cmd += ["-p80", "-m"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=seconds + 30).stdout
    # -v: "<thread>: <loop>: <latency us>" per loop.
    lat = [int(m.group(1)) for m in re.finditer(r"^\s*\d+:\s+\d+:\s+(\d+)", out, re.M)]
    return [x * 1e-6 for x in lat[int(rate * 0.5) :]]


def wake_rows(seconds: float, turns: int = 5, log=print) -> list[dict]:
    """The daemon's wake-up latency at 1 and 10 kHz against cyclictest at the same rate,
    priority and CPU (SCHED_FIFO 80 with mlockall as root, pinned to the last CPU), in
    alternating turns; each turn's p50 and p99 are kept, the goal is judged on their medians
    over the turns (report.system_lines)."""
    realtime = os.geteuid() == 0
    rows = []
    for rate in (1000.0, 10000.0):
        ours, base, per_turn = [], [], []
        for turn in range(turns):
            log(f"wake-up latency at {rate / 1e3:g} kHz: turn {turn + 1} of {turns}")
            with netns.maybe_namespace("dvf_bench") as prefix:
                r = _inside(
                    prefix,
                    "wake",
                    str(rate),
                    str(seconds),
                    str(int(realtime)),
                    timeout=seconds + 60,
                )
            ours.extend(r["wake_s"])
            ct = _cyclictest(rate, seconds, realtime)
            if ct is None:
                log("cyclictest not found (apt-get install rt-tests): no baseline")
            else:
                base.extend(ct)
                per_turn.append(
                    [float(np.percentile(x, q)) * 1e6 for x in (r["wake_s"], ct) for q in (50, 99)]
                )
        rows.append(
            {
                "group": "system",
                "name": f"daemon wake-up latency at {rate / 1e3:g} kHz",
                "baseline": "cyclictest (rt-tests) at the same rate and priority",
                "detail": f"{turns} turns of {seconds:g} s each, first 0.5 s dropped; "
                + ("SCHED_FIFO 80, mlockall" if realtime else "not root: SCHED_OTHER")
                + f"; both pinned to CPU {rt_cpu()} (the daemon's listener off it); wake-ups "
                "only (cyclictest skips the "
                "periods it missed, the daemon runs them at once: those ticks did not sleep)",
                "ours_us": quantiles_us(ours),
                "base_us": quantiles_us(base) if base else None,
                "turns_us": per_turn,  # [ours p50, ours p99, cyclictest p50, p99] per turn
                "samples": len(ours),
            }
        )
    return rows


def e2e_row(seconds: float, log=print) -> dict:
    log("end-to-end latency: bare LCM round trip, then the daemon")
    with netns.maybe_namespace("dvf_bench") as prefix:
        r = _inside(prefix, "e2e", str(seconds), timeout=3 * seconds + 60)
    return {
        "group": "system",
        "name": "end-to-end latency: joint sample out, proxy state that used it back (udpm)",
        "baseline": f"the same through a C++ pong answering once per {r['period_us'] / 1e3:g} "
        "ms control period, as the daemon",
        "detail": f"{seconds:g} s at 1 kHz each; messages {r['sizes'][0]} B out, "
        f"{r['sizes'][1]} B back; the proxy state leaves once per control period with the "
        "samples of its ticks, so a sample waits up to a period for it: the baseline waits "
        "alike; the bare round trip (a pong answering at once) is "
        + " / ".join(f"{v:.0f}" for v in quantiles_us(r["bare_s"]))
        + " us",
        "ours_us": quantiles_us(r["e2e_s"]),
        "base_us": quantiles_us(r["batched_s"]),
        "bare_us": quantiles_us(r["bare_s"]),
        "samples": len(r["e2e_s"]),
    }


def auth_row(seconds: float, turns: int = 3, log=print) -> dict:
    """The daemon's compute time per tick under `dvf-rt up`, authenticated against the same run
    on an open bus, in alternating turns: verifying runs in the receive thread and signing in
    the publishing thread, so the real-time thread's figures should not move."""
    windows: dict[bool, dict[str, list[float]]] = {
        s: {"p50_s": [], "p99_s": [], "window_s": []} for s in (True, False)
    }
    for turn in range(turns):
        for signed in (True, False):
            what = "authenticated" if signed else "open bus"
            log(f"compute time, {what}: turn {turn + 1} of {turns}")
            with netns.maybe_namespace("dvf_bench") as prefix:
                r = _inside(prefix, "auth", str(seconds), str(int(signed)), timeout=seconds + 120)
            if r["authenticated"] != [int(signed)]:
                raise RuntimeError(
                    f"{what}: the daemon reported authenticated={r['authenticated']}"
                )
            for q in windows[signed]:
                windows[signed][q].extend(r[q])

    def medians(w):
        return [1e6 * float(np.median(w["p50_s"])), 1e6 * float(np.median(w["p99_s"]))]

    return {
        "group": "system",
        "name": "daemon compute time per tick, authenticated (dvf-rt up)",
        "baseline": "the same run on an open bus",
        "detail": f"{turns} alternating turns of {seconds:g} s armed each; medians over the "
        f"status windows ({1e3 * np.median(windows[True]['window_s']):.0f} ms each) of each "
        "window's p50 and p99",
        "compute_us": medians(windows[True]),
        "base_compute_us": medians(windows[False]),
        "windows": [len(windows[True]["p99_s"]), len(windows[False]["p99_s"])],
    }


def rss_kib(pid: int) -> int | None:
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    m = re.search(r"VmRSS:\s+(\d+) kB", text)
    return int(m.group(1)) if m else None


def _daemon_pid(root: int) -> int | None:
    """The dvf-rtd below process `root` (dvf-rt up starts it)."""
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            text = status.read_text()
        except OSError:
            continue
        if re.search(r"^Name:\s+dvf-rtd$", text, re.M):
            pid = int(status.parent.name)
            p = pid
            while p > 1:
                try:
                    p = int(
                        re.search(
                            r"^PPid:\s+(\d+)", Path(f"/proc/{p}/status").read_text(), re.M
                        ).group(1)
                    )
                except (OSError, AttributeError):
                    break
                if p == root:
                    return pid
    return None


def long_run(seconds: float, out: Path, log=print) -> dict:
    """`dvf-rt up --duration S` with the daemon's resident memory sampled every second, then
    `dvf-rt replay` of its log timed against the run's length."""
    out.mkdir(parents=True, exist_ok=True)
    logfile = out / "bench_long.lcm"
    log(f"long run: dvf-rt up --duration {seconds:g} (memory sampled each second)")
    with netns.maybe_namespace("dvf_bench") as prefix:
        up = subprocess.Popen(
            prefix
            + [program("dvf-rt"), "up", "--duration", str(seconds), "--log", str(logfile)]
            + ["--force"],  # the bench's own file, rewritten each run
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        tail: list[str] = []
        reader = threading.Thread(target=lambda: tail.extend(up.stdout), daemon=True)
        reader.start()
        samples: list[tuple[float, int]] = []
        t0, pid = time.monotonic(), None
        while up.poll() is None:
            pid = pid or _daemon_pid(up.pid)
            kib = rss_kib(pid) if pid else None
            if kib is not None:
                samples.append((time.monotonic() - t0, kib))
            time.sleep(1.0)
        reader.join(timeout=5)
    if up.returncode != 0:
        raise RuntimeError("dvf-rt up failed:\n" + "".join(tail[-20:]))
    log("replaying the long run's log")
    t1 = time.monotonic()
    rep = subprocess.run(
        [program("dvf-rt"), "replay", str(logfile)], capture_output=True, text=True
    )
    replay_s = time.monotonic() - t1
    # The run time it replayed (all of it, or up to an input the logger lost) and why it stopped
    done = re.search(r"\(([0-9.]+) s of the run", rep.stdout)
    replayed = float(done.group(1)) if done else 0.0
    stopped = next((ln for ln in rep.stdout.splitlines() if "replayed the" in ln), "")
    wake = long_wake(logfile)
    t = np.array([s[0] for s in samples])
    kib = np.array([s[1] for s in samples], float)
    first = kib[(t > 1.0) & (t < 3.0)]
    late = kib[t > t.max() - 60.0]
    return {
        "wake": {
            "group": "system",
            "name": f"daemon wake-up over a {seconds / 60:g}-minute run (dvf-rt up)",
            "baseline": "the 1 kHz tick's budget",
            "detail": f"every tick of the run's log that slept ({wake['slept']} of "
            f"{wake['ticks']}; the others caught up an overrun at once); the daemon as dvf-rt "
            "up runs it, the VM's host stalls included",
            "long_us": wake["quantiles_us"],
            "over_budget": wake["over_budget"],
            "budget_us": 1e6 / 1000.0,
            "ticks": wake["ticks"],
        },
        "rss": {
            "group": "system",
            "name": f"daemon resident memory over a {seconds / 60:g}-minute run",
            "baseline": "its size after the first second",
            "detail": f"VmRSS of dvf-rtd each second under dvf-rt up ({len(kib)} samples)",
            "first_kib": float(np.median(first)) if len(first) else float(kib[0]),
            "last_kib": float(np.median(late)),
            "max_kib": float(kib.max()),
        },
        "replay": {
            "group": "system",
            "name": f"replay of a {seconds / 60:g}-minute 1 kHz log (dvf-rt replay, bit for bit)",
            "baseline": "real time",
            "detail": f"{logfile.stat().st_size / 1e6:.1f} MB log; {replayed:.1f} s of the run "
            f"replayed, exit {rep.returncode}"
            + (f"; stopped early: {stopped.split(': ', 1)[-1]}" if stopped else ""),
            "seconds": replay_s,
            "speed": replayed / replay_s,
            "ok": rep.returncode == 0 and replayed > 0.0,
        },
    }


def long_wake(logfile: Path, budget_s: float = 1e-3) -> dict:
    """The wake-up latency of every tick of a run's log that slept (proxy_state_t.wake where
    slept): p50, p99, p99.99 and max [us], the ticks logged, those that slept, and those that
    woke later than budget_s."""
    from ..runlog import read_events

    wake, ticks = [], 0
    for _, m in read_events(logfile, {PROXY_STATE_CHANNEL}):
        ticks += m.num_ticks
        wake.extend(w for w, slept in zip(m.wake, m.slept) if slept)
    w = np.asarray(wake, float)
    return {
        "quantiles_us": [float(v) for v in np.percentile(w * 1e6, (50, 99, 99.99, 100))],
        "ticks": ticks,
        "slept": len(w),
        "over_budget": int(np.sum(w > budget_s)),
    }


def sweep_row(log=print) -> dict:
    """The Fig. 5 sweep (54 cases) on one process and on all cores."""
    times = {}
    cores = os.cpu_count() or 1
    for jobs in (1, cores):
        with tempfile.TemporaryDirectory() as d:
            log(f"fig5 sweep with {jobs} process(es)")
            t0 = time.monotonic()
            subprocess.run(
                [
                    program("dvf-rt"),
                    "experiment",
                    "fig5",
                    "--jobs",
                    str(jobs),
                    "--out",
                    d,
                ],
                check=True,
                capture_output=True,
            )
            times[jobs] = time.monotonic() - t0
    return {
        "group": "system",
        "name": "the Fig. 5 sweep (dvf-rt experiment fig5: 54 cases)",
        "baseline": "the same sweep on one process",
        "detail": f"{cores} cores",
        "one_s": times[1],
        "all_s": times[cores],
        "speedup": times[1] / times[cores],
        "cores": cores,
    }


if __name__ == "__main__":
    what = sys.argv[1]
    if what == "wake":
        result = _collect_wake(float(sys.argv[2]), float(sys.argv[3]), sys.argv[4] == "1")
    elif what == "e2e":
        result = _collect_e2e(float(sys.argv[2]))
    elif what == "auth":
        result = _collect_auth(float(sys.argv[2]), sys.argv[3] == "1")
    else:
        raise SystemExit(f"unknown measurement {what!r}: wake, e2e or auth")
    print(json.dumps(result))
