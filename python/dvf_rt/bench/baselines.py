"""Baselines timed in Python: the numpy oracle of the whole cycle (dvf_rt.oracle.cycle, the
same inputs as dvf-rt-bench's cycle rows), the SE(3) closed forms in numpy and, as context,
scipy's general matrix exponential and logarithm."""

from __future__ import annotations

import time

import numpy as np

from ..device import DEFAULT_URDF
from ..oracle import cycle as oc
from ..oracle import se3
from ..oracle.device import chain

Q_MID = np.array([0.0, 0.7, -1.0, 0.0, 0.5, 0.0])


def joint_sample(k: int) -> np.ndarray:
    """The joint stream of dvf-rt-bench's cycle rows (bench_main.cpp: joint_sample)."""
    t = 1e-3 * k
    return (
        Q_MID + 0.05 * np.sin(2 * np.pi * 0.7 * t + np.arange(6)) + 0.01 * np.sin(2 * np.pi * 3 * t)
    )


def bench_pose() -> np.ndarray:
    """Its start pose: beside the sphere's pole, tilted off its normal (rpy = (0.05, 0.34, 0))."""
    cr, sr, cp, sp = np.cos(0.05), np.sin(0.05), np.cos(0.34), np.sin(0.34)
    g = np.eye(4)
    g[:3, :3] = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]) @ np.array(
        [[1, 0, 0], [0, cr, -sr], [0, sr, cr]]
    )
    g[:3, 3] = [0.005, 0.0, 0.0163]
    return g


def oracle_cycle(k_p: float = 20.0) -> oc.Cycle:
    """The numpy cycle on the bench scenario: default limits and gains but k_p, dft."""
    law = oc.Law(k_p, 1.0, 0.1, 0.1, v_max=0.5, w_max=10.0, a_max=20.0, alpha_max=400.0)
    return oc.Cycle(
        chain(DEFAULT_URDF), oc.BeatingSphere([0, 0, 0], 0.015, 0.005, 40.0), law, bench_pose()
    )


def _spread(x) -> list[float]:
    x = np.asarray(x)
    return [float(np.median(x)), float(x.min()), float(x.max())]


def numpy_cycle(reps: int, periods: int) -> dict[str, list[float]]:
    """ns of the oracle's control tick and of a 5-tick period, per repetition."""
    cyc = oracle_cycle()
    k = 0
    while k < 400:
        cyc.update(joint_sample(k))
        k += 1
    full, period = [], []
    for _ in range(reps):
        one, whole = [], []
        for _ in range(periods):
            t0 = time.perf_counter_ns()
            cyc.update(joint_sample(k))
            t1 = time.perf_counter_ns()
            for j in range(1, 5):
                cyc.update(joint_sample(k + j))
            t2 = time.perf_counter_ns()
            k += 5
            one.append(t1 - t0)
            whole.append(t2 - t0)
        full.append(np.mean(one))
        period.append(np.mean(whole))
    return {
        "control tick (estimator solve, reference, DVF law, proxy)": _spread(full),
        "one 5 ms control period (5 ticks)": _spread(period),
    }


def python_se3(reps: int, calls: int) -> dict[str, dict[str, list[float]]]:
    """ns per call, on the twists of dvf-rt-bench's se3 rows, of the closed forms in numpy
    (dvf_rt.oracle.se3: eqs. 5, 20 and 7), under "closed", and of scipy.linalg's general
    expm / logm of the 4x4 twist matrix, under "scipy"."""
    from scipy.linalg import expm, logm

    i = np.arange(1024)
    a = 2.5 * (i + 0.5) / 1024
    w = np.stack(
        [
            a * np.cos(0.7 * i),
            a * np.sin(0.7 * i) * np.cos(0.3 * i),
            a * np.sin(0.7 * i) * np.sin(0.3 * i),
        ],
        1,
    )
    v = np.stack([0.1 * np.sin(i), 0.2 * np.cos(i), np.full(1024, 0.05)], 1)
    twists = [np.r_[wi, vi] for wi, vi in zip(w, v)]
    hats = []
    for wi, vi in zip(w, v):
        M = np.zeros((4, 4))
        M[:3, :3] = se3.hat(wi)
        M[:3, 3] = vi
        hats.append(M)
    poses = [se3.exp(X) for X in twists]
    out: dict[str, dict[str, list[float]]] = {"closed": {}, "scipy": {}}
    for kind, name, f, args in (
        ("closed", "exp", se3.exp, twists),
        ("closed", "log", se3.log, poses),
        ("closed", "adjoint", se3.adjoint, poses),
        ("scipy", "exp", expm, hats),
        ("scipy", "log", logm, poses),
    ):
        per = []
        for _ in range(reps):
            t0 = time.perf_counter_ns()
            for j in range(calls):
                f(args[j & 1023])
            per.append((time.perf_counter_ns() - t0) / calls)
        out[kind][name] = _spread(per)
    return out
