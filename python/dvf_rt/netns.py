"""A fresh network namespace with multicast routed on lo, for LCM traffic that must stay on
this machine and meet no other run's (the tests, the benchmarks). Needs root and iproute2."""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import time
import uuid


def available() -> bool:
    return os.geteuid() == 0 and shutil.which("ip") is not None


@contextlib.contextmanager
def network_namespace(tag: str = "dvf"):
    """Yields the command prefix (`ip netns exec NAME`) that runs a program inside it."""
    name = f"{tag}_{uuid.uuid4().hex[:10]}"
    subprocess.run(["ip", "netns", "add", name], check=True)
    try:
        prefix = ["ip", "netns", "exec", name]
        subprocess.run(prefix + ["ip", "link", "set", "lo", "up"], check=True)
        subprocess.run(prefix + ["ip", "route", "add", "224.0.0.0/4", "dev", "lo"], check=True)
        yield prefix
    finally:
        end_processes(name)
        subprocess.run(["ip", "netns", "del", name], check=False)


def end_processes(name: str, grace: float = 2.0) -> None:
    """Ends whatever still runs in namespace `name` (what a run that failed before stopping
    its peers left behind): SIGTERM, then SIGKILL for what is left after `grace` [s], so that
    nothing outlives the namespace and loads the host for the runs after it."""

    def pids() -> list[int]:
        out = subprocess.run(["ip", "netns", "pids", name], capture_output=True, text=True)
        return [int(p) for p in out.stdout.split()]

    for sig in (signal.SIGTERM, signal.SIGKILL):
        left = pids()
        if not left:
            return
        for pid in left:
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + grace
        while pids() and time.monotonic() < deadline:
            time.sleep(0.05)


@contextlib.contextmanager
def maybe_namespace(tag: str = "dvf"):
    """network_namespace's prefix as root, else [] (the default udpm group is then shared with
    whatever else runs)."""
    if not available():
        yield []
        return
    with network_namespace(tag) as prefix:
        yield prefix
