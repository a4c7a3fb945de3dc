"""The real-time paths never allocate, and the check that says so can fail.

dvf-rt-rtcheck counts every way onto the heap (operator new, malloc, calloc, realloc) and arms
Eigen's allocation guard (EIGEN_RUNTIME_NO_MALLOC) while the paths run."""

import json
import subprocess

import pytest

from dvf_rt.arm import PANDA_URDF
from dvf_rt.device import DEFAULT_URDF
from dvf_rt.lcm_io import tool_path

# The daemon's whole tick: input arbiter, safety machine, cycle and record (DaemonCore).
DAEMON_TICK = "daemon tick (arbiter, safety, freeze, hold, configure, record; device, dft, delay)"
REAL_TIME_PATHS = {
    "step sphere none",
    "step sphere dc",
    "step sphere dft",
    "step ellipsoid",
    "step circle curve",
    "proxy step",
    "estimator push and estimate",
    "estimator observer push and estimate",
    "arm tool jacobian and twist to joints",
    "cycle with an arm",
    DAEMON_TICK,
}


def rtcheck(tool):
    out = subprocess.run(
        [str(tool_path(tool)), str(DEFAULT_URDF), str(PANDA_URDF)],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    ).stdout
    return {r["path"]: r for r in map(json.loads, out.splitlines())}


@pytest.fixture(scope="module")
def counts():
    return rtcheck("dvf-rt-rtcheck")


def test_the_counter_sees_every_kind_of_allocation(counts):
    for path in (
        "self-check: operator new",
        "self-check: Eigen temporary (malloc)",
        "self-check: calloc and realloc",
    ):
        assert counts[path]["allocations"] >= 2000, path


def test_real_time_paths_make_no_heap_allocation(counts):
    assert REAL_TIME_PATHS <= counts.keys()
    for path in REAL_TIME_PATHS:
        assert counts[path]["allocations"] == 0, path
        assert counts[path]["eigen_guard"] == 0, path


def test_the_daemon_tick_is_checked_through_every_state(counts):
    """The tick's check counts what it ran through: armed, held and frozen, so that a path
    that never left one state cannot pass for the whole tick."""
    states = counts["daemon tick: ticks by state"]
    assert min(states["armed"], states["hold"], states["frozen"]) > 500, states


def test_the_check_fails_on_a_core_with_one_hidden_temporary():
    faulty = rtcheck("dvf-rt-rtcheck-faulty")
    for path in ("estimator push and estimate", DAEMON_TICK):
        assert faulty[path]["allocations"] > 0, path
        assert faulty[path]["eigen_guard"] > 0, path
