"""The real-time paths never allocate: counted by the C++ checker with a replaced new."""

import json
import subprocess

from dvf_rt.device import DEFAULT_URDF
from dvf_rt.lcm_io import tool_path


def test_real_time_paths_make_no_heap_allocation():
    out = subprocess.run(
        [str(tool_path("dvf-rt-rtcheck")), str(DEFAULT_URDF)],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    ).stdout
    counts = {r["path"]: r["allocations"] for r in map(json.loads, out.splitlines())}
    assert counts.pop("self-check (allocates)") >= 2000  # the counter sees allocations
    assert len(counts) == 8
    assert counts == dict.fromkeys(counts, 0)
