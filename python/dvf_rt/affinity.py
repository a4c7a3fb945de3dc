"""Keeping Python processes off the CPU a real-time thread is pinned to (realtime.cpu)."""

from __future__ import annotations

import os


def keep_off_cpu(cpu: int) -> None:
    """Runs this process, and the children it starts after this, on the CPUs it may use but
    `cpu`: a process woken there would delay the real-time thread pinned to it. Nothing when
    `cpu` < 0 (no pinning) or when it is the only CPU allowed."""
    others = set(os.sched_getaffinity(0)) - {cpu}
    if cpu >= 0 and others:
        os.sched_setaffinity(0, others)
