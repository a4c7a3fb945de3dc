"""The C++ rows: dvf-rt-bench, and the same se3 and dynamics rows computed by Pinocchio
(PyPI `pin`), compiled on first use against the installed wheel and run in turns with ours."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np

from ..device import DEFAULT_URDF
from ..lcm_io import tool_path

HERE = Path(__file__).resolve().parent


def run_core(reps: int, calls: int, only: str | None = None) -> list[dict]:
    cmd = [str(tool_path("dvf-rt-bench")), str(DEFAULT_URDF), "--reps", str(reps)]
    cmd += ["--calls", str(calls)] + (["--only", only] if only else [])
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    return [json.loads(line) for line in out.splitlines()]


def _timing_header() -> Path:
    """cpp/bench/timing.hpp: in the source tree, or shipped beside this file."""
    for p in (HERE / "timing.hpp", HERE.parents[2] / "cpp" / "bench" / "timing.hpp"):
        if p.exists():
            return p
    raise FileNotFoundError("timing.hpp not found beside dvf_rt.bench or in cpp/bench")


def pinocchio_binary(log=print) -> Path | None:
    """The compiled Pinocchio baseline, or None (with the reason logged) when `pin` or a C++
    compiler is missing. Cached under ~/.cache/dvf_rt by the hash of its inputs."""
    try:
        import pinocchio
    except ImportError:
        log("pinocchio baseline: skipped (pip install pin)")
        return None
    # .../cmeel.prefix/lib/pythonX.Y/site-packages/pinocchio/__init__.py
    prefix = Path(pinocchio.__file__).resolve().parents[4]
    cxx = shutil.which(os.environ.get("CXX", "c++"))
    if cxx is None or not (prefix / "include" / "pinocchio").exists():
        log("pinocchio baseline: skipped (no C++ compiler or no Pinocchio headers in the wheel)")
        return None
    src = HERE / "pinocchio_baseline.cpp"
    timing = _timing_header()
    key = hashlib.sha256(src.read_bytes() + timing.read_bytes() + pinocchio.__version__.encode())
    out = Path.home() / ".cache" / "dvf_rt" / f"pinocchio-baseline-{key.hexdigest()[:16]}"
    if out.exists():
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    log(f"pinocchio baseline: compiling against pin {pinocchio.__version__} (about a minute)")
    defs = [
        "BOOST_MPL_LIMIT_LIST_SIZE=30",
        "BOOST_MPL_LIMIT_VECTOR_SIZE=30",
        "BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
        "BOOST_FUSION_INVOKE_MAX_ARITY=12",
        "PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION",
        "PINOCCHIO_WITH_URDFDOM",
        "NDEBUG",
    ]
    cmd = [cxx, "-std=c++17", "-O3", *(f"-D{d}" for d in defs)]
    cmd += [f"-I{timing.parent}", f"-I{prefix / 'include'}", "-isystem", "/usr/include/eigen3"]
    cmd += [str(src), "-o", str(out), f"-L{prefix / 'lib'}", "-lpinocchio_default"]
    cmd += ["-lpinocchio_parsers", f"-Wl,-rpath,{prefix / 'lib'}"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        log("pinocchio baseline: compile failed:\n" + r.stderr[-2000:])
        return None
    return out


def with_pinocchio(reps: int, calls: int, turns: int = 5, log=print) -> list[dict]:
    """Our se3 and dynamics rows and Pinocchio's, run in `turns` alternating processes; each
    row gets Pinocchio as a baseline with the ratios of the turns' medians."""
    binary = pinocchio_binary(log)
    if binary is None:
        return []
    per = max(1, reps // turns)
    ours, theirs = [], []
    for _ in range(turns):
        ours.append(run_core(per, calls, "se3") + run_core(per, calls, "dynamics"))
        out = subprocess.run(
            [str(binary), str(DEFAULT_URDF), str(per), str(calls)],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        theirs.append([json.loads(line) for line in out.splitlines()])
    import pinocchio

    def median_ns(runs: list[list[dict]], row: dict) -> np.ndarray:
        key = (row["group"], row["name"])
        return np.array(
            [next(r for r in t if (r["group"], r["name"]) == key)["ours_ns"][0] for t in runs]
        )

    rows = []
    for row in ours[0]:
        if not any((r["group"], r["name"]) == (row["group"], row["name"]) for r in theirs[0]):
            continue
        a, b = median_ns(ours, row), median_ns(theirs, row)
        ratio = a / b
        rows.append(
            {
                "group": row["group"],
                "name": row["name"],
                "baseline": f"Pinocchio {pinocchio.__version__} (C++)",
                "reps": per * turns,
                "calls": calls,
                "ours_ns": [float(np.median(a)), float(a.min()), float(a.max())],
                "base_ns": [float(np.median(b)), float(b.min()), float(b.max())],
                "ratio": [float(np.median(ratio)), float(ratio.min()), float(ratio.max())],
            }
        )
    return rows
