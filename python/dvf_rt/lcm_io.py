"""LCM helpers on the Python side: the bundled C++ tool and the loopback self-test."""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"


def with_receive_buffer(url: str, size: int = 4 << 20) -> str:
    """A udpm URL asking for a `size`-byte socket receive buffer (the kernel caps it at
    net.core.rmem_max) unless it names one: the logger's, so that the socket holds what
    arrives while the whole process, LCM's receive thread with it, is stopped for a few
    hundred milliseconds (with the default 208 KiB, a 0.6 s stop lost 90 of 600 joints). Other
    providers are returned as they are."""
    if not url.startswith("udpm://") or "recv_buf_size=" in url:
        return url
    return url + ("&" if "?" in url else "?") + f"recv_buf_size={size}"


# Messages LCM may queue per subscription while the handler is busy: its default, 30, is 30 ms
# of a 1 kHz channel, and LCM's receive thread drops what does not fit, whatever room the
# socket has; 20 s of the busiest channel, about 10 MB of DVF messages at most.
QUEUE_CAPACITY = 20_000


def subscribe(lc, channel: str, handler, capacity: int = QUEUE_CAPACITY):
    """lc.subscribe with room for `capacity` messages waiting for the handler: for a peer that
    must see every message of a fast channel (the logger, the relays), whose handler a host
    stall or a busy CPU delays."""
    sub = lc.subscribe(channel, handler)
    sub.set_queue_capacity(capacity)
    return sub


def tool_path(name: str = "dvf-rt-lcm") -> Path:
    """Path of a C++ executable shipped inside the package (``dvf_rt/bin``)."""
    path = Path(__file__).resolve().parent / "bin" / name
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f"{path}: the dvf_rt C++ tool {name!r} is missing; reinstall")
    return path


def run_tool(*args: str, timeout: float = 30.0) -> str:
    """Run ``dvf-rt-lcm ARGS`` and return its standard output."""
    done = subprocess.run(
        [str(tool_path()), *args], capture_output=True, text=True, timeout=timeout, check=False
    )
    if done.returncode != 0:
        raise RuntimeError(f"dvf-rt-lcm {' '.join(args)} failed: {done.stderr.strip()}")
    return done.stdout


def lcm_versions() -> dict[str, str]:
    """Versions of the liblcm the C++ side links and of the generator of the types."""
    out = {}
    for line in run_tool("version").splitlines():
        key, _, value = line.partition(" ")
        out[key] = value
    return out


def cpp_fingerprints() -> dict[str, int]:
    """LCM type name -> fingerprint, as compiled into the C++ side."""
    out = {}
    for line in run_tool("fingerprints").splitlines():
        name, value = line.split()
        out[name] = int(value, 16)
    return out


def loopback_selftest(
    url: str = DEFAULT_URL, count: int = 3, timeout: float = 5.0
) -> dict[str, float]:
    """Send status_t messages from Python to the C++ echo peer over `url` and back.

    Returns the number of round trips and their worst latency in seconds. Raises
    RuntimeError when a message does not come back within `timeout`.
    """
    import lcm

    from .lcmtypes import status_t

    tag = f"{os.getpid()}_{time.monotonic_ns()}"
    ch_out, ch_back = f"DVF_SELFTEST_OUT_{tag}", f"DVF_SELFTEST_BACK_{tag}"
    lc = lcm.LCM(url)
    received: list[status_t] = []
    sub = lc.subscribe(ch_back, lambda _ch, data: received.append(status_t.decode(data)))
    peer = subprocess.Popen(
        [str(tool_path()), "echo", url, ch_out, ch_back, str(count), str(int(timeout * 1000))],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        if peer.stdout.readline().strip() != "ready":
            raise RuntimeError(f"LCM echo peer did not start: {peer.stderr.read().strip()}")
        worst = 0.0
        for i in range(count):
            msg = status_t()
            msg.utime = int(time.time() * 1e6)
            msg.seq = i
            msg.component = "dvf-rt-info"
            msg.message = f"ping {i}"
            sent = time.monotonic()
            lc.publish(ch_out, msg.encode())
            deadline = sent + timeout
            while len(received) <= i:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise RuntimeError(f"no LCM echo for message {i} on {url} within {timeout} s")
                lc.handle_timeout(max(1, int(left * 1000)))
            worst = max(worst, time.monotonic() - sent)
            if received[i].seq != i or received[i].message != f"echo: ping {i}":
                raise RuntimeError(f"LCM echo {i} came back altered: {received[i].message!r}")
        return {"round_trips": float(count), "worst_latency_s": worst}
    finally:
        lc.unsubscribe(sub)
        try:
            peer.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            peer.kill()
            peer.wait()
