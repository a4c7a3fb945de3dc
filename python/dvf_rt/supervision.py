"""Children that do not outlive the `dvf-rt up` that started them, however it dies.

`up` starts each child with DVF_RT_SUPERVISOR set to its own pid; the child, first thing, asks
the kernel for SIGTERM when its parent dies (prctl PR_SET_PDEATHSIG) and leaves at once when
that parent is already gone. SIGTERM stops a peer as Ctrl-C does and stops dvf-rtd, which
disarms on the way (its C++ side does the same in cpp/apps/dvf_rtd.cpp)."""

from __future__ import annotations

import ctypes
import os
import signal

ENV = "DVF_RT_SUPERVISOR"
PR_SET_PDEATHSIG = 1  # <sys/prctl.h>


def child_environment() -> dict:
    """The environment for a child of this process that must stop when it dies."""
    return {**os.environ, ENV: str(os.getpid())}


def follow_supervisor() -> None:
    """In a child started with child_environment(): SIGTERM when the parent dies; exit now if it
    already has. The variable is removed, so this process's own children are not bound to up."""
    supervisor = os.environ.pop(ENV, None)
    if supervisor is None:
        return
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG)")
    if os.getppid() != int(supervisor):  # up died before the request was in place
        raise SystemExit(f"the dvf-rt up that started this (pid {supervisor}) is gone")
