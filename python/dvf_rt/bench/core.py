"""The C++ rows: dvf-rt-bench, and the same se3, dynamics and arm rows computed by Pinocchio
(PyPI `pin`), compiled on first use against the installed wheel and run in turns with ours."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np

from ..arm import PANDA_URDF, panda_limits
from ..device import DEFAULT_URDF
from ..lcm_io import tool_path

HERE = Path(__file__).resolve().parent
# The headers the Pinocchio baseline shares with dvf-rt-bench (cpp/bench).
SHARED_HEADERS = ("timing.hpp", "arm_trajectory.hpp")


def _csv(values) -> str:
    return ",".join(repr(float(v)) for v in values)


def arm_args() -> list[str]:
    """dvf-rt-bench's --arm: the shipped Panda (data/panda_limits.json), its tool the TCP."""
    p = panda_limits()
    return ["--arm", str(PANDA_URDF), p["base"], p["tool"]] + [
        _csv(p[k]) for k in ("acceleration", "jerk", "ready")
    ]


def run_core(reps: int, calls: int, only: str | None = None) -> list[dict]:
    cmd = [str(tool_path("dvf-rt-bench")), str(DEFAULT_URDF), "--reps", str(reps)]
    cmd += ["--calls", str(calls)] + (["--only", only] if only else []) + arm_args()
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    return [json.loads(line) for line in out.splitlines()]


def _shared_dir() -> Path:
    """cpp/bench's shared headers: shipped beside this file, or in the source tree."""
    for d in (HERE, HERE.parents[2] / "cpp" / "bench"):
        if all((d / h).exists() for h in SHARED_HEADERS):
            return d
    raise FileNotFoundError(f"{SHARED_HEADERS} not found beside dvf_rt.bench or in cpp/bench")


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
    shared = _shared_dir()
    key = hashlib.sha256(
        src.read_bytes()
        + b"".join((shared / h).read_bytes() for h in SHARED_HEADERS)
        + pinocchio.__version__.encode()
    )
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
    cmd += [f"-I{shared}", f"-I{prefix / 'include'}", "-isystem", "/usr/include/eigen3"]
    cmd += [str(src), "-o", str(out), f"-L{prefix / 'lib'}", "-lpinocchio_default"]
    cmd += ["-lpinocchio_parsers", f"-Wl,-rpath,{prefix / 'lib'}"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        log("pinocchio baseline: compile failed:\n" + r.stderr[-2000:])
        return None
    return out


def with_pinocchio(reps: int, calls: int, turns: int = 5, log=print) -> list[dict]:
    """Our se3, dynamics and arm rows and Pinocchio's, run in `turns` alternating processes;
    each row gets Pinocchio as a baseline with the ratios of the turns' medians."""
    binary = pinocchio_binary(log)
    if binary is None:
        return []
    from .. import core as bound

    per = max(1, reps // turns)
    gain = bound.TwistToJoints.DEFAULTS["centering_gain"]  # the SNS's null-space motion
    ours, theirs = [], []
    for _ in range(turns):
        ours.append(sum((run_core(per, calls, g) for g in ("se3", "dynamics", "arm")), []))
        p = panda_limits()
        arm = [str(PANDA_URDF), p["tool"], _csv(p["ready"]), repr(float(gain))]
        out = subprocess.run(
            [str(binary), str(DEFAULT_URDF), str(per), str(calls), *arm],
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
        theirs_row = next(
            (r for r in theirs[0] if (r["group"], r["name"]) == (row["group"], row["name"])), None
        )
        if theirs_row is None:
            continue
        what = f": {theirs_row['baseline']}" if theirs_row["baseline"] else ""
        if "twist_check" in theirs_row:
            # the same states: the twists demanded of both, summed, agree
            a_sum, b_sum = row["twist_check"], theirs_row["twist_check"]
            if abs(a_sum - b_sum) > 1e-9 * abs(a_sum):
                raise RuntimeError(
                    f"pinocchio baseline: {row['name']}: its twists (sum |V|^2 {b_sum!r}) are "
                    f"not dvf-rt-bench's ({a_sum!r}): not the same states"
                )
        a, b = median_ns(ours, row), median_ns(theirs, row)
        ratio = a / b
        rows.append(
            {
                "group": row["group"],
                "name": row["name"],
                "baseline": f"Pinocchio {pinocchio.__version__} (C++){what}",
                "reps": per * turns,
                "calls": calls,
                "ours_ns": [float(np.median(a)), float(a.min()), float(a.max())],
                "base_ns": [float(np.median(b)), float(b.min()), float(b.max())],
                "ratio": [float(np.median(ratio)), float(ratio.min()), float(ratio.max())],
            }
        )
    return rows
