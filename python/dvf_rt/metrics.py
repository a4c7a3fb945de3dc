"""Performance metrics of a run (paper eqs. 30-32 and Table 5), on numpy arrays."""

from __future__ import annotations

import numpy as np


def tte(e_p: np.ndarray) -> float:
    """Translational tracking error: RMS of e_p = |p - p_d| (eq. 30) [m]."""
    return float(np.sqrt(np.mean(np.square(e_p))))


def rte(e_r: np.ndarray) -> float:
    """Rotational tracking error: RMS of e_r = |psi| (eq. 30) [rad]."""
    return float(np.sqrt(np.mean(np.square(e_r))))


def vector_correlation(a: np.ndarray, b: np.ndarray) -> float:
    """Vector Pearson correlation of eqs. 31-32 between (n, 3) series a and b.

    sum (a - mean a) . (b - mean b) / sqrt(sum |a - mean a|^2 sum |b - mean b|^2);
    NaN when either series is constant.
    """
    da, db = a - a.mean(axis=0), b - b.mean(axis=0)
    den = np.sqrt(np.sum(da * da) * np.sum(db * db))
    return float(np.sum(da * db) / den) if den > 0 else float("nan")


def following_indices(V_C: np.ndarray, F_b: np.ndarray) -> tuple[float, float]:
    """(RFI, TFI) of eqs. 31-32: V_C^b = admittance output + log-error feedback (n, 6),
    F^b = (m^b, f^b) (n, 6)."""
    return vector_correlation(V_C[:, :3], F_b[:, :3]), vector_correlation(V_C[:, 3:], F_b[:, 3:])


def correlation_table(V_C: np.ndarray, F_b: np.ndarray) -> np.ndarray:
    """Table 5: Pearson correlation of each component of V_C^b (rows: w_x..v_z) with each of
    F^b (columns: m_x..f_z), after standardising. NaN where a component is constant."""

    def standardise(x):
        sd = x.std(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            return (x - x.mean(axis=0)) / sd

    zv, zf = standardise(V_C), standardise(F_b)
    return zv.T @ zf / V_C.shape[0]


def last_outside_band(e_p: np.ndarray, band: float, counted: np.ndarray | None = None) -> int:
    """Index of the last (counted) sample with e_p above `band` [m], -1 when there is none: the
    error has settled from the next sample on."""
    outside = e_p > band if counted is None else (e_p > band) & counted
    idx = np.flatnonzero(outside)
    return int(idx[-1]) if len(idx) else -1


def summary(run: dict, settle: float = 0.0) -> dict[str, float]:
    """TTE [m], RTE [rad], RFI and TFI of a simulate() run, after `settle` seconds."""
    t = run["t"]
    if not (np.isfinite(settle) and settle >= 0.0):
        raise ValueError(f"summary: settle = {settle}: expected a finite time >= 0 [s]")
    keep = t >= settle
    if not keep.any():
        raise ValueError(
            f"summary: settle = {settle} s leaves no sample of a run that ends at "
            f"{t[-1] if len(t) else 0.0:g} s; expected a shorter settle time"
        )
    V_C = run["V_adm"][keep] + run["V_fb"][keep]
    rfi, tfi = following_indices(V_C, run["F_T"][keep])
    return {
        "TTE": tte(run["e_p"][keep]),
        "RTE": rte(run["e_r"][keep]),
        "RFI": rfi,
        "TFI": tfi,
    }
