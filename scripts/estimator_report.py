"""Both wrench-estimator modes against the true hand on the virtual Omni: docs/estimator.md
(unaligned relative RMS force error per axis, group delay, model error) and
docs/estimator.png (the estimates against the hand). Run: .venv/bin/python
scripts/estimator_report.py"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from dvf_rt import core
from dvf_rt.calibration.regressor import parameters
from dvf_rt.device import load_model, perturbed_urdf

Q = np.array([0.0, 0.7, -1.0, 0.0, 0.5, 0.0])
DOCS = Path(__file__).resolve().parents[1] / "docs"


def perturbed_path(mass: float, friction: float, spread: float = 0.0, seed: int = 1) -> Path:
    out = Path(tempfile.mkdtemp()) / "omni.urdf"
    return perturbed_urdf(out, mass, friction, spread=spread, seed=seed)


def perturbed(mass: float, friction: float, spread: float = 0.0):
    return load_model(perturbed_path(mass, friction, spread))


def measure(
    model, device_model, mode, profile, quantization=1e-4, duration=8.0, device_kw=None, **kw
):
    device = core.VirtualDevice(
        device_model, Q, seed=0, quantization=quantization, **(device_kw or {})
    )
    run = device.run(profile, duration)
    # the adaptive window as a user configures it for their encoders: its band their step,
    # its longest window 60 samples at 1e-4 rad, 30 at 1e-5 (the crawl shows sooner)
    fine = 0 < quantization < 1e-4
    window = {"encoder_step": quantization or 1e-4, "friction_window": 30 if fine else 60}
    est = core.WrenchEstimator(model, mode=mode, **{**window, **kw})
    F = np.array(
        [(est.push(t, q), est.estimate(t).F_S)[1] for t, q in zip(run["t"], run["q_meas"])]
    )
    keep = slice(2000, None)
    return run["t"][keep], F[keep, 3:], run["F_S"][keep, 3:], est


def rel(F, ref):
    return float(np.sqrt(np.mean(np.sum((F - ref) ** 2, 1)) / np.mean(np.sum(ref**2, 1))))


def delay(F, ref, t, f):
    E = np.exp(-2j * np.pi * f * t)[:, None]
    a, b = (F * E).sum(0), (ref * E).sum(0)
    return float(np.sum(np.angle(b * np.conj(a)) * np.abs(b) ** 2) / np.sum(np.abs(b) ** 2)) / (
        2 * np.pi * f
    )


def excited(unit_urdf, unit_kw=None, seconds=60.0, seed=0):
    """What a lab records of a unit: `seconds` of dvf-rt device --excite (in process, the same
    excitation and tracker), its periods averaged."""
    from dvf_rt.calibration import excitation as ex
    from dvf_rt.calibration import identify as idf
    from dvf_rt.config import DEVICE_START
    from dvf_rt.device import DEFAULT_URDF
    from dvf_rt.oracle.device import chain

    nominal, limits = chain(DEFAULT_URDF), ex.joint_limits(DEFAULT_URDF)
    e = ex.design(DEFAULT_URDF, DEVICE_START, seed=seed)
    device = core.VirtualDevice(load_model(unit_urdf), e.start(), seed=1, **(unit_kw or {}))
    t, q, tau = ex.record(device, ex.Tracker(e, nominal, limits, 1000.0), seconds, 1000.0)
    return idf.average_periods(t, q, tau, e.period)


def calibrate(unit_urdf, unit_kw=None, bandwidth=None, periodic=None):
    """dvf-rt calibrate's fit of a unit's excitation, its truth (the unit's base parameters), a
    held-out excitation (another draw) scored as --validate does, and the calibrated model."""
    from dvf_rt.calibration import excitation as ex
    from dvf_rt.calibration import identify as idf
    from dvf_rt.calibration.regressor import links_from
    from dvf_rt.calibration.urdf import write_urdf
    from dvf_rt.device import DEFAULT_URDF
    from dvf_rt.oracle.device import chain

    nominal, limits = chain(DEFAULT_URDF), ex.joint_limits(DEFAULT_URDF)
    periodic = periodic or excited(unit_urdf, unit_kw)
    cal = idf.fit(periodic, nominal, limits, bandwidth=bandwidth or idf.BANDWIDTH)
    cal.periodic = periodic
    cal.truth = cal.base.K @ parameters(chain(unit_urdf))
    held = excited(unit_urdf, unit_kw, 30.0, seed=7)
    cal.held_out = [
        idf.predict(th, held, nominal, limits, bandwidth or idf.BANDWIDTH)
        for th in (cal.theta, cal.nominal)
    ]
    out = Path(tempfile.mkdtemp()) / "calibrated.urdf"
    write_urdf(DEFAULT_URDF, links_from(cal.theta, nominal), out, "estimator_report")
    return cal, load_model(out)


def coverage(cal) -> tuple[int, int, list[str]]:
    """(intervals of identified parameters holding the truth, identified parameters, the names
    of those whose interval misses it)"""
    lo, hi = cal.interval()
    ident = cal.identified
    inside = ident & (lo <= cal.truth) & (cal.truth <= hi)
    missed = [cal.base.names[j] for j in np.flatnonzero(ident & ~inside)]
    return int(inside.sum()), int(ident.sum()), missed


def calibration_text(cal, cal_s, errors, matched, wide) -> str:
    """The calibration rows' account: what was identified, its intervals against the truth,
    the held-out torques, the wider band's trade and the goals."""
    from dvf_rt.calibration import identify as idf

    parts = []
    for label, c in (("Without", cal), ("with", cal_s)):
        inside, ident, _ = coverage(c)
        (err, rms), (nom, _) = c.held_out
        parts.append(
            f"{label} the structural mismatch: {ident} of {len(c.beta)} base parameters "
            f"identified (condition number {c.condition:.3g}), the truth inside {inside} of "
            f"their 95 % intervals; on a held-out excitation the torque error per actuated "
            "joint "
            + ", ".join(f"{100 * a / r:.2g} %" for a, r in zip(err, rms))
            + " of its RMS (the shipped URDF: "
            + ", ".join(f"{100 * a / r:.2g} %" for a, r in zip(nom, rms))
            + ")"
        )
    counts = {idf.BANDWIDTH: [0, 0], 10.0: [0, 0]}
    missed = []
    for seed in range(1, 6):
        unit = perturbed_path(1.0, 1.2, 0.15, seed)
        periodic = cal.periodic if seed == 1 else excited(unit)
        for band in counts:
            c = calibrate(unit, bandwidth=band, periodic=periodic)[0]
            inside, ident, names = coverage(c)
            counts[band][0] += inside
            counts[band][1] += ident
            if band == idf.BANDWIDTH:
                missed += names
    (a, b), (a10, b10) = counts[idf.BANDWIDTH], counts[10.0]
    missed = ", ".join(f"{k} ({missed.count(k)})" for k in sorted(set(missed)))
    parts.append(
        f"over five such units (their links drawn with five seeds) the truth is inside {a} of "
        f"the {b} intervals of identified parameters ({100 * a / b:.0f} % at "
        f"{idf.BANDWIDTH:g} Hz, where 95 % is claimed; missed, times: "
        f"{missed}); with harmonics to 10 Hz (`--bandwidth "
        f"10`) {a10} of {b10} ({100 * a10 / b10:.0f} %), but that fit moves the passive "
        "gimbal's first moments where the data hardly see them, and the driver's gravity "
        "compensation by them drives the gimbal past its limits (the estimator drops those "
        "samples): the observer's error with the hand "
        + " / ".join(f"{100 * e:.0f} %" for e in wide)
        + " (x / y / z)"
    )
    errs, phantom = errors["links +-15 %, friction +20 %, calibrated"]
    ratio = max(e / m for e, m in zip(errs, matched))
    goal = "met" if ratio <= 1.2 and phantom < 5e-3 else "NOT met"
    return (
        "Calibrated rows: the unit excited for 60 s (`dvf-rt device --excite`'s excitation "
        "and tracker, in process), fitted as `dvf-rt calibrate` does, and the calibrated URDF "
        "given to both the driver's gravity compensation and the estimator; the errors with "
        "the hand are on other runs than the excitation (held out). "
        + "; ".join(parts)
        + f". Goal (observer error within 1.2x of the matched unit's on every axis, phantom "
        f"force < 5 mN): worst axis {ratio:.2f}x, phantom {phantom * 1e3:.2f} mN: {goal}."
    )


def defaults(function) -> dict:
    import inspect

    return {k: p.default for k, p in inspect.signature(function).parameters.items()}


def main() -> None:
    from dvf_rt.calibration import excitation as excitation_module
    from dvf_rt.calibration import identify

    fit, ex = defaults(identify.fit), defaults(excitation_module.design)
    model = load_model()
    axes = {"x": [1.0, 0, 0], "y": [0, 1.0, 0], "z": [0, 0, 1.0]}
    lines = [
        "# The surgeon's wrench: both estimator modes against the true hand",
        "",
        "Generated by `scripts/estimator_report.py` on the virtual Omni (mid-workspace, "
        "encoder steps of 1e-4 rad unless said), 8 s runs, the first 2 s left out. Errors are "
        "RMS of the force error over the force's RMS, **not aligned** by any delay; the "
        "delay is the group delay of the 0.5 Hz component (phase).",
        "",
        "| case | mode | err x | err y | err z | delay x / y / z |",
        "|---|---|---|---|---|---|",
    ]
    cases = [("0.5 Hz sinusoid", 1e-4), ("0.5 Hz sinusoid, 1e-5 rad encoders", 1e-5)]
    for label, quant in cases:
        for mode, extra in (
            ("sg", {}),
            ("observer", {}),
            ("observer, no adaptive friction window", {"friction_window": 0}),
            ("observer (window 11)", {"velocity_window": 11}),
        ):
            m = mode.split()[0].rstrip(",")
            errs, dels = [], []
            for axis in axes.values():
                t, F, ref, _ = measure(
                    model, model, m, core.WrenchProfile("sinusoid", axis=axis), quant, **extra
                )
                errs.append(rel(F, ref))
                dels.append(delay(F, ref, t, 0.5))
            lines.append(
                f"| {label} | {mode} | "
                + " | ".join(f"{e * 100:.1f} %" for e in errs)
                + " | "
                + " / ".join(f"{d * 1e3:.1f}" for d in dels)
                + " ms |"
            )
    still = []
    for m in ("sg", "observer"):
        _, F, _, _ = measure(model, model, m, core.WrenchProfile("none"))
        still.append(f"{m} {np.sqrt(np.mean(np.sum(F**2, 1))):.1e} N")
    lines += ["", "Held still (no hand, RMS of the estimate): " + ", ".join(still) + "."]
    lines += [
        "",
        "Across frequencies (force along y), and the figure-8 hand:",
        "",
        "| hand | sg err | sg delay | observer err | observer delay |",
        "|---|---|---|---|---|",
    ]
    for f in (0.2, 0.5, 1.0, 2.0, 5.0):
        row = []
        for m in ("sg", "observer"):
            t, F, ref, _ = measure(
                model, model, m, core.WrenchProfile("sinusoid", axis=axes["y"], frequency=f)
            )
            row += [f"{rel(F, ref) * 100:.1f} %", f"{delay(F, ref, t, f) * 1e3:.1f} ms"]
        lines.append(f"| sinusoid {f:g} Hz | " + " | ".join(row) + " |")
    row = []
    for m in ("sg", "observer"):
        t, F, ref, _ = measure(model, model, m, core.WrenchProfile("figure8"))
        row += [f"{rel(F, ref) * 100:.1f} %", ""]
    lines.append("| figure-8 | " + " | ".join(row) + " |")
    lines += [
        "",
        "Against a device that differs from the estimator's model (0.5 Hz, per axis):",
        "",
        "| device | mode | err x | err y | err z |",
        "|---|---|---|---|---|",
    ]
    for label, mass, friction in (
        ("masses +15 %", 1.15, 1.0),
        ("masses -15 %", 0.85, 1.0),
        ("friction +20 %", 1.0, 1.2),
    ):
        true = perturbed(mass, friction)
        for m in ("sg", "observer"):
            errs = [
                rel(*measure(model, true, m, core.WrenchProfile("sinusoid", axis=a))[1:3])
                for a in axes.values()
            ]
            lines.append(
                f"| {label} | {m} | " + " | ".join(f"{e * 100:.1f} %" for e in errs) + " |"
            )
    # The units a lab meets: each link off on its own, the driver compensating gravity with
    # the shipped URDF, a counterbalance off, friction the model has no term for.
    unit_path = perturbed_path(1.0, 1.2, spread=0.15)
    unit = load_model(unit_path)
    nominal = {"compensation": "nominal", "nominal": model}
    structural = {"stribeck": 0.5, "ripple": 0.2}
    cal, cal_model = calibrate(unit_path)
    cal_s, cal_s_model = calibrate(unit_path, structural)
    by_cal = {"compensation": "nominal", "nominal": cal_model}
    by_cal_s = {"compensation": "nominal", "nominal": cal_s_model, **structural}
    units = (
        ("matches the model", "own", model, {}),
        ("links +-15 % each (mass, inertia, centre of mass), friction +20 %", "own", unit, {}),
        ("the same", "nominal", unit, nominal),
        (
            "the same, counterbalance 10 % off",
            "nominal x 1.1",
            unit,
            {**nominal, "compensation_scale": 1.1},
        ),
        (
            "matches the model; Stribeck +50 %, ripple 20 % of Coulomb",
            "own",
            model,
            {"stribeck": 0.5, "ripple": 0.2},
        ),
        ("matches the model, passive", "none", model, {"compensation": "none"}),
        ("links +-15 %, friction +20 %, calibrated", "calibrated", unit, by_cal),
        (
            "the same with Stribeck +50 %, ripple 20 %, calibrated",
            "calibrated",
            unit,
            by_cal_s,
        ),
    )
    estimator_of = {id(by_cal): cal_model, id(by_cal_s): cal_s_model}
    lines += [
        "",
        "Units that differ from the model where a real one does, the estimator (observer) "
        "keeping the shipped model. Compensation: the motors' gravity torque, by the unit's "
        "own model (a driver that knows it), by the shipped model (a driver with the URDF; "
        "x 1.1: a counterbalance or motor constant 10 % off), none, or by the calibrated "
        "URDF (which the estimator then uses too). Released with no hand: "
        "the phantom force is the RMS of the estimate 0.05-0.5 s after release, the creep how "
        "far the stylus has moved by 0.5 s (what makes a released tool drift). The errors "
        "with the 0.5 Hz hand per axis need the unit to stay in its workspace under a hand "
        "that only pushes: where the compensation is off it drifts into its joint limits "
        "instead (a person's hand would hold it and feel the difference).",
        "",
        "| unit | compensation | phantom force | creep | err x | err y | err z |",
        "|---|---|---|---|---|---|---|",
    ]
    errors = {}
    for label, comp, true, device_kw in units:
        est_model = estimator_of.get(id(device_kw), model)
        device = core.VirtualDevice(true, Q, seed=0, **device_kw)
        run = device.run(core.WrenchProfile("none"), 0.5)
        est = core.WrenchEstimator(est_model, mode="observer")
        F = np.array(
            [(est.push(t, q), est.estimate(t).F_S)[1] for t, q in zip(run["t"], run["q_meas"])]
        )
        phantom = np.sqrt(np.mean(np.sum(F[50:, 3:] ** 2, 1)))
        creep = np.linalg.norm(run["X_BS"][-1][:3, 3] - run["X_BS"][0][:3, 3])
        errs = ["drifts off"] * 3
        if comp in ("own", "calibrated"):
            errs = []
            for a in axes.values():
                hand = core.WrenchProfile("sinusoid", axis=a)
                t, F, ref, _ = measure(est_model, true, "observer", hand, device_kw=device_kw)
                errs.append(rel(F, ref))
            errors[label] = (errs, phantom)
            errs = [f"{e * 100:.1f} %" for e in errs]
        lines.append(
            f"| {label} | {comp} | {phantom * 1e3:.2f} mN | {creep * 1e3:.2f} mm | "
            + " | ".join(errs)
            + " |"
        )
    matched = errors["matches the model"][0]
    wide_model = calibrate(unit_path, bandwidth=10.0, periodic=cal.periodic)[1]
    wide = []
    for a in axes.values():
        hand = core.WrenchProfile("sinusoid", axis=a)
        kw = {"compensation": "nominal", "nominal": wide_model}
        wide.append(rel(*measure(wide_model, unit, "observer", hand, device_kw=kw)[1:3]))
    lines += ["", calibration_text(cal, cal_s, errors, matched, wide)]
    lines += [
        "",
        "Reading the delays: a phase delay wraps past half a period (sg at 5 Hz: a delay "
        "near 100 ms reads as a negative one) and means little where the error is large "
        "(0.2 Hz: the slow joints move a few encoder steps and low-speed friction dominates "
        "both modes).",
        "The x axis at 1e-4 rad: the force along x (stretching the arm) turns the elbow so "
        "slowly that it crawls inside the Coulomb friction's smoothing band (|qd| < 0.01 "
        "rad/s) the whole time: the elbow's torque is its speed, and the encoder shows that "
        "speed as a step every few tens of ms. The adaptive window on the raw encoders "
        "(`friction_window`, Janabi-Sharifi, Hayward and Chen 2000) sees the crawl and lowers "
        "the x error (compare the row without it), at a few ms more delay on x; the short "
        "filter alone cannot. With 1e-5 rad encoders the same rows show what finer encoders "
        "buy.",
        "",
        "## Calibration (`dvf-rt device --excite`, `dvf-rt calibrate`)",
        "",
        "The dynamics are linear in each link's ten inertial parameters and each joint's "
        "damping and Coulomb level: tau = Y(q, qd, qdd) theta, Y built by Newton-Euler in the "
        "link frames (`dvf_rt.calibration.regressor`, held to 1e-12 against the numpy oracle "
        f"and KDL). The excitation is periodic (Swevers et al. 1997): per actuated joint "
        f"{ex['harmonics']} harmonics of {1 / ex['period']:g} Hz, the best conditioned of "
        "seeded draws within the joint and torque limits, tracked by the driver's "
        "feed-forward of the shipped model plus PD on the encoders; what the motors applied is "
        "logged (`device_command_t`). The fit averages "
        "the periods after the first, takes q, qd and qdd per harmonic up to the band "
        "(`--bandwidth`), filters the torques and every regressor column the same way, and "
        "uses the actuated joints' rows at about the band's Nyquist rate. Base parameters "
        "(the combinations the chain can tell apart) come from QR with column pivoting on "
        "random states; their posterior, each joint weighted by its residual, has a prior at "
        f"the shipped URDF ({100 * fit['spread']:g} % of each mass and inertia, the mass times "
        f"5 mm on each first moment, {100 * fit['spread']:g} % of each friction): a parameter "
        f"is identified where the data shrink its standard error below {fit['determined']:g} "
        "of the prior's, and what the log does not excite stays "
        "near nominal, with that reason. The URDF written is the parameter set whose base "
        "parameters are the most probable under that posterior, nearest the nominal along "
        "what the base parameters do not see, each link's pseudo-inertia positive definite. "
        "Refused: a log that does not repeat at its period, an actuated joint that swings "
        f"over less than {100 * fit['min_swing']:g} % of its range, or a clean fit (residual "
        f"within {100 * fit['max_misfit']:g} % of each joint's torque) that identifies fewer "
        f"than {fit['min_identified']} parameters; a fit that leaves more "
        "unexplained is said (the unit has friction the model has no term for). What this "
        "cannot see: the motors' torque constant. Every torque is the commanded one times "
        "it, so every identified parameter comes out divided by it; a known mass on the "
        "stylus (its gravity a known term in the same regression) fixes the scale.",
        "",
        "## The observer's momentum and C^T qd",
        "",
        "The observer needs p = M(q) qd and C(q, qd)^T qd at every 1 kHz sample. Both come "
        "from one recursive pass over the chain (`device_momentum`), with no mass matrix: "
        "with S_i joint i's screw and V_i the twist of the link after it (spatial, rotation "
        "first) and H_i the summed spatial momenta I_k V_k of the links joint i moves, "
        "p_i = S_i . H_i, and, since T = qd^T M qd / 2 and Lagrange's equations give "
        "dT/dq = Mdot qd - C qd = C^T qd (Mdot = C + C^T), (C^T qd)_i = dT/dq_i = "
        "H_i . [V_i, S_i]: moving joint i turns every later screw and link inertia about "
        "S_i, and the two changes of T cancel but for the bracket of S_i with V_i. It is "
        "exact (held to 1e-12 against complex-step derivatives of the numpy oracle's kinetic "
        "energy, tests/test_device.py) where the earlier central difference of M along the "
        "motion had an O((h qd)^2) error and cost three mass matrices and a Coriolis pass "
        "(the benchmark rows `momentum M qd and C(q, qd)^T qd` and `observer sample`, "
        "docs/benchmarks.md).",
    ]
    (DOCS / "estimator.md").write_text("\n".join(lines) + "\n")

    from dvf_rt.plot import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 3.5))
    for m, style in (("sg", "C1"), ("observer", "C2")):
        t, F, ref, est = measure(model, model, m, core.WrenchProfile("sinusoid", axis=axes["y"]))
        ax.plot(t, F[:, 1], style, lw=0.8, label=f"{m} (delay {est.delay * 1e3:.0f} ms)")
    ax.plot(t, ref[:, 1], "k", lw=1.2, label="the hand")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("f_y, stylus frame [N]")
    ax.legend(loc="upper right", fontsize=8)
    save_figure(fig, DOCS / "estimator.png")
    print((DOCS / "estimator.md").read_text())


if __name__ == "__main__":
    main()
