"""The beating heart as it is really seen (issue 25, not in the paper): the heart tracker's
forecast of the surface from delayed, noisy frames, against the true motion, beside the two
naive baselines of the same frames (the last frame held; the last two extrapolated), with and
without the ECG, for a 3D-ultrasound-like and an endoscope-like modality; what each source of
error costs; and the TTE of the whole loop (`dvf-rt up --observe`) against the true surface.

The truth (dvf_rt.tracking.heart_truth) is no tracker's model: a 12-harmonic waveform, heart
rate varying with respiration (+-5 %) and from beat to beat (+-3 %), a diastole that takes up
the variation, beat-to-beat amplitude (3 %), ectopic beats (one in 30) and two-harmonic
respiration, 72 beats/min. The error of a surface is taken under the tool, at the true sphere's
top. Frames are lost (2 %) and displaced by 5 mm (1 %) at random."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .runner import describe, markdown_table, run_cases, write_csv

MODALITIES = ("ultrasound", "endoscope")
PRIOR_SECONDS = 60.0  # [s] of each seed's truth the interval prior is scored on
# Issue 25's goals [mm]: the forecast's RMS, the loop's TTE, and the held frame's RMS it quotes
GOALS = {"ultrasound": (0.3, 0.4), "endoscope": (0.1, 0.15)}
FACTOR = 5.0  # at least this much better than holding
SEEDS = tuple(range(1, 11))  # three alone (1-3) flattered the endoscope's forecast
SETTLE = 8.0  # [s] the tracker's warm-up, left out
# A loop run a HOLD left without SETTLE seconds armed in a row (up's exit 1: nothing measured)
# is run again, at most this many runs in all, and said so on stderr: in a 12 s short run
# one host stall's HOLD after 4 s armed leaves nothing to measure.
ATTEMPTS = 3
# The error budget: the truth or the modality with one source taken away, then the run with
# one added (the last three: their cost is what they add).
ADDED = 3
BUDGET = (
    ("as run", {}, {}, {}),
    ("no noise", {}, {"sigma": 1e-7}, {}),
    ("no latency", {}, {"latency": 0.0}, {}),
    ("no lost or displaced frames", {}, {"drop_rate": 0.0, "outlier_rate": 0.0}, {}),
    ("no ectopic beats", {"ectopic_rate": 0.0}, {}, {}),
    (
        "no beat-to-beat variability",
        {"hrv_beat": 0.0, "amplitude_spread": 0.0, "ectopic_rate": 0.0},
        {},
        {},
    ),
    (
        "no heart-rate variability at all",
        {"hrv_beat": 0.0, "hrv_respiration": 0.0, "amplitude_spread": 0.0, "ectopic_rate": 0.0},
        {},
        {},
    ),
    ("registered by touching 8 points", {}, {}, {"registration": 8}),
    ("stamps 10 ms late, not calibrated", {}, {}, {"stamp_error": 0.010}),
    ("stamps 10 ms late, calibrated", {}, {}, {"stamp_error": 0.010, "calibrated": True}),
)


# A correction's blend-out against the default's (TrackerConfig.jerk_limit): error against
# smoothness; the last, the fixed 80 ms blend the tracker had before the jerk limit.
TRADES = (
    ("jerk limit 300 m/s^3", {"jerk_limit": 300.0}),
    ("jerk limit 3000 m/s^3", {"jerk_limit": 3000.0}),
    ("blend fixed at 80 ms", {"blend_min": 0.08, "blend": 0.08}),
)


def simulated_registration(modality, touches: int, seed: int) -> np.ndarray:
    """The registration error E = X_WI_estimated X_IW of the touch procedure: the tip at
    `touches` points spread over 40 mm (the arm's tip known to 0.1 mm), each seen by the
    modality to its sigma; the true X_IW a rotation of 30 deg and 0.1 m."""
    from ..tracking.calibration import register_points
    from ..tracking.scoring import misregistration

    rng = np.random.default_rng(seed)
    X_IW = misregistration(0.1, np.radians(30), seed=seed)
    p_W = rng.uniform(-0.02, 0.02, (touches, 3))
    tip = p_W + 0.0001 * rng.standard_normal(p_W.shape)
    p_I = p_W @ X_IW[:3, :3].T + X_IW[:3, 3] + modality.sigma * rng.standard_normal(p_W.shape)
    X_WI, _ = register_points(tip, p_I)
    return X_WI @ X_IW


def simulated_stamp_residual(modality, stamp_error: float, seed: int) -> float:
    """[s] what the latency calibration leaves of `stamp_error`: a tracked point moved by the
    robot along a 0.5-3 Hz chirp of 10 mm for 10 s, imaged at the modality's rate and noise,
    its stamps late by stamp_error."""
    from ..tracking.calibration import estimate_stamp_offset

    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 10.0, 0.001)
    x = 0.01 * np.sin(2 * np.pi * (0.5 * t + 0.125 * t * t))
    t_a = np.arange(0.0, 10.0, 1.0 / modality.rate)
    seen = np.interp(t_a, t, x) + modality.sigma * rng.standard_normal(len(t_a))
    return estimate_stamp_offset(t, x, t_a + stamp_error, seen) - stamp_error


def forecast_case(args):
    """(modality, ECG, seed, case label) -> [..., forecast, held, linear RMS [mm], jerk, sigma]."""
    from .. import core
    from ..tracking.heart_truth import HeartTruth
    from ..tracking.imaging import modality
    from ..tracking.scoring import run_tracking
    from ..tracking.tracker import TrackerConfig

    name, ecg, seed, label, duration = args
    trades = {t: ({}, {}, {"config": kw}) for t, kw in TRADES}
    truth_kw, mod_kw, run_kw = trades.get(label) or next(b[1:] for b in BUDGET if b[0] == label)
    mod = modality(name, **mod_kw)
    truth = HeartTruth(duration, seed=seed, **truth_kw)
    kw = {}
    if "registration" in run_kw:
        kw["X_WI_error"] = simulated_registration(mod, run_kw["registration"], seed)
    if "stamp_error" in run_kw:
        kw["stamp_error"] = run_kw["stamp_error"]
        if run_kw.get("calibrated"):
            kw["stamp_error"] = simulated_stamp_residual(mod, run_kw["stamp_error"], seed)
    config = TrackerConfig(use_ecg=ecg, **run_kw.get("config", {}))
    r = run_tracking(truth, mod, config, seed=seed + 100, **kw)
    settled = r.t >= SETTLE
    distrusted = sum(bit for bit, _, default in core.CONFIDENCE.values() if default)
    trusted = settled & ((r.flags & distrusted) == 0)
    e = r.error("forecast")[trusted]
    return [
        name,
        ecg,
        seed,
        label,
        r.rms("forecast", SETTLE) * 1e3,
        r.rms("held", SETTLE) * 1e3,
        r.rms("linear", SETTLE) * 1e3,
        r.jerk(SETTLE),
        float(np.nanmedian(r.sigma[settled])) * 1e3,
        float(np.mean(r.flags[settled] != 0)),
        float(np.sqrt(np.mean(e * e))) * 1e3 if trusted.any() else float("nan"),
        float(np.mean(trusted[settled])),
        float(np.sqrt(np.mean((r.forecast[settled, 2, 2] + r.forecast[settled, 2, 3]) ** 2))),
        float(np.sqrt(np.mean(np.sum(truth.rates(r.t[settled], 2)[:, 2:], axis=1) ** 2))),
    ]


def loop_case(args):
    """(modality, tool "proxy", "panda" or "panda, sharp") -> TTE [mm] of `dvf-rt up
    --observe` (with --robot kdl for the Panda: up's ARM_JERK_LIMIT, or with "sharp" the
    tracker's own default) against the true surface, and against the tracker's."""
    import subprocess
    import sys
    import tempfile

    from .. import netns
    from ..runlog import load_run, run_summary
    from ..tracking.tracker import TrackerConfig

    name, tool, duration = args
    with tempfile.TemporaryDirectory() as d, netns.maybe_namespace("dvf_trk") as prefix:
        cmd = [sys.executable, "-m", "dvf_rt.cli", "up", "--observe", name]
        cmd += ["--duration", str(duration), "--settle", str(SETTLE), "-q"]
        cmd += ["--robot", "kdl"] if tool.startswith("panda") else []
        if tool == "panda, sharp":  # the tracker's own default instead of up's for an arm
            conf = Path(d) / "track.toml"
            conf.write_text(f"[peers.track]\njerk-limit = {TrackerConfig().jerk_limit!r}\n")
            cmd += ["--config", str(conf)]
        for attempt in range(1, ATTEMPTS + 1):
            log = Path(d) / f"run{attempt}.lcm"
            done = subprocess.run(
                prefix + cmd + ["--log", str(log)],
                capture_output=True,
                text=True,
                timeout=duration + 120,
            )
            unsettled = " 0 control cycles measured" in done.stdout
            if done.returncode == 0 or not unsettled or attempt == ATTEMPTS:
                break
            print(
                f"tracking: {name}, {tool}: no {SETTLE:g} s armed in a row to measure after "
                f"(a HOLD, most often a host stall's, restarts the count): run again "
                f"({attempt} of {ATTEMPTS - 1})",
                file=sys.stderr,
            )
        if done.returncode != 0:
            raise RuntimeError(
                f"dvf-rt up failed ({done.returncode}): {done.stdout[-600:]}{done.stderr[-600:]}"
            )
        s = run_summary(load_run(log), settle=SETTLE)
    return [name, tool, s["TTE_true"] * 1e3, s["TTE"] * 1e3]


def tracker_timing(seconds: float = 20.0) -> dict:
    """[us] p50, p99 and max of the Python tracker's work per output tick, per ultrasound
    frame and per R-wave (scoring.run_tracking's timings), timed in process: the benchmark the
    issue asks the tracker's language to be chosen by (a 1 kHz output leaves 1000 us a tick)."""
    from ..tracking.heart_truth import HeartTruth
    from ..tracking.imaging import modality
    from ..tracking.scoring import run_tracking

    # a first run, not timed: numpy's first calls load what they use (seen as 6 ms once)
    run_tracking(HeartTruth(5.0, seed=SEEDS[1]), modality("ultrasound"), seed=SEEDS[1])
    timings: dict = {}
    truth = HeartTruth(seconds, seed=SEEDS[0])
    run_tracking(truth, modality("ultrasound"), seed=SEEDS[0], timings=timings)

    def stats(ns):
        us = np.array(ns) / 1e3
        return {
            "p50": float(np.median(us)),
            "p99": float(np.percentile(us, 99)),
            "max": float(us.max()),
        }

    return {k: stats(timings[k]) for k in ("tick", "frame", "r_wave")}


def interval_prior(seconds: float = 60.0) -> dict:
    """[ms] RMS error of the open beat's interval prior over the normal beats (none of the two
    before or after ectopic) of the seeds' truths: CardiacPhase.predicted_interval (the
    respiratory fit) and the last interval, the predictor it replaced."""
    from ..tracking.cardiac_phase import CardiacPhase
    from ..tracking.heart_truth import HeartTruth

    errors: dict = {"fit": [], "last": []}
    for seed in SEEDS:
        truth, phase = HeartTruth(seconds, seed=seed), CardiacPhase()
        for k, r in enumerate(truth.r_waves[:-1]):
            phase.add_r_wave(r)
            if k >= 14 and not truth.ectopic[k - 2 : k + 2].any():
                true = truth.r_waves[k + 1] - r
                errors["fit"].append(phase.predicted_interval() - true)
                errors["last"].append(r - truth.r_waves[k - 1] - true)
    return {k: 1e3 * float(np.sqrt(np.mean(np.square(v)))) for k, v in errors.items()}


def mean_of(rows, **match) -> dict:
    keys = {"name": 0, "ecg": 1, "label": 3}
    sel = [r for r in rows if all(r[keys[k]] == v for k, v in match.items())]
    return {
        "forecast": float(np.mean([r[4] for r in sel])),
        "spread": (float(np.min([r[4] for r in sel])), float(np.max([r[4] for r in sel]))),
        "held": float(np.mean([r[5] for r in sel])),
        "linear": float(np.mean([r[6] for r in sel])),
        "jerk": float(np.max([r[7] for r in sel])),
        "sigma": float(np.mean([r[8] for r in sel])),
        "flagged": float(np.mean([r[9] for r in sel])),
        "trusted_rms": float(np.sqrt(np.nanmean([r[10] ** 2 for r in sel]))),
        "trusted": float(np.mean([r[11] for r in sel])),
        "accel": float(np.sqrt(np.mean([r[12] ** 2 for r in sel]))),
        "true_accel": float(np.sqrt(np.mean([r[13] ** 2 for r in sel]))),
    }


def run(out: Path, short: bool = False, jobs: int | None = None) -> list:
    """Rows (modality, ECG, seed, case, forecast, held, linear [mm], jerk [m/s^3], sigma [mm],
    flagged share), then one per loop run ("dvf-rt up", modality, TTE true, TTE own [mm])."""
    from ..tracking.tracker import TrackerConfig

    duration = 20.0 if short else 40.0
    seeds = SEEDS[:1] if short else SEEDS
    cases = [
        (m, ecg, s, "as run", duration) for m in MODALITIES for ecg in (True, False) for s in seeds
    ]
    cases += [(m, True, s, b[0], duration) for m in MODALITIES for b in BUDGET[1:] for s in seeds]
    cases += [(m, True, s, t[0], duration) for m in MODALITIES for t in TRADES for s in seeds]
    rows = run_cases(forecast_case, cases, jobs, "tracking")
    write_csv(
        out / "tracking.csv",
        [
            "modality",
            "ecg",
            "seed",
            "case",
            "forecast_mm",
            "held_mm",
            "linear_mm",
            "jerk_m_s3",
            "sigma_mm",
            "flagged",
            "trusted_forecast_mm",
            "trusted",
            "accel_rms_m_s2",
            "true_accel_rms_m_s2",
        ],
        rows,
    )
    # one daemon at a time: two real-time loops on two cores would time each other
    loop_cases = [(m, "proxy") for m in MODALITIES] + [
        ("ultrasound", "panda"),
        ("ultrasound", "panda, sharp"),
    ]
    loops = run_cases(
        loop_case,
        [(m, tool, 12.0 if short else 30.0) for m, tool in loop_cases],
        1,
        "tracking (dvf-rt up)",
    )
    write_csv(out / "tracking_loop.csv", ["modality", "tool", "tte_true_mm", "tte_own_mm"], loops)
    timing = tracker_timing(10.0 if short else 30.0)
    prior = interval_prior(PRIOR_SECONDS)

    def verdict(value, goal):
        return f"{goal:g}: " + ("met" if value <= goal else "NOT met")

    table = []
    for m in MODALITIES:
        for ecg in (True, False):
            a = mean_of(rows, name=m, ecg=ecg, label="as run")
            goal, _ = GOALS[m]
            ratio = a["held"] / a["forecast"]
            table.append(
                [
                    m,
                    "yes" if ecg else "no",
                    f"{a['forecast']:.3f} ({a['spread'][0]:.3f}-{a['spread'][1]:.3f})",
                    f"{a['held']:.3f}",
                    f"{a['linear']:.3f}",
                    f"{ratio:.1f}x",
                    f"{a['sigma']:.2f}",
                    f"{100 * a['flagged']:.1f} %",
                    f"{a['trusted_rms']:.3f} ({100 * a['trusted']:.0f} %)",
                    f"{a['jerk']:.0f}",
                    verdict(a["forecast"], goal)
                    + ("" if ratio >= FACTOR else f"; {FACTOR:g}x NOT met")
                    if ecg
                    else "",
                ]
            )
    budget = []
    for m in MODALITIES:
        base = mean_of(rows, name=m, ecg=True, label="as run")["forecast"]
        for i, (label, *_) in enumerate(BUDGET):
            v = mean_of(rows, name=m, ecg=True, label=label)["forecast"]
            cost = v - base if i >= len(BUDGET) - ADDED else base - v
            budget.append([m, label, f"{v:.3f}", "" if i == 0 else f"{cost:+.3f}"])
    from ..tracking.tracker import ARM_JERK_LIMIT

    loop_rows = [
        [
            m,
            {
                "proxy": "proxy",
                "panda": f"Panda (dvf-rt up --robot kdl: jerk limit {ARM_JERK_LIMIT:g} m/s^3)",
                "panda, sharp": "Panda, the tracker's default jerk limit "
                f"({TrackerConfig().jerk_limit:g} m/s^3)",
            }[tool],
            f"{tte:.3f}",
            f"{own:.4f}",
            verdict(tte, GOALS[m][1]),
        ]
        for m, tool, tte, own in loops
    ]
    default = f"jerk limit {TrackerConfig().jerk_limit:g} m/s^3 (default)"
    blend_rows = []
    for m in MODALITIES:
        for label in ("as run", *(t[0] for t in TRADES)):
            a = mean_of(rows, name=m, ecg=True, label=label)
            blend_rows.append(
                [
                    m,
                    default if label == "as run" else label,
                    f"{a['forecast']:.3f}",
                    f"{a['accel']:.2f}",
                    f"{a['true_accel']:.2f}",
                    f"{a['jerk']:.0f}",
                ]
            )
    (out / "tracking.md").write_text(
        "# The beating heart, as it is seen\n\n"
        + describe(__doc__)
        + f"Each row is the mean over {len(seeds)} seeds of {duration:g} s runs, the first "
        f"{SETTLE:g} s left out, the forecast's range over the seeds beside it; `sigma` is "
        "the tracker's own 1-sigma of the surface "
        "(environment_t.sigma), `flagged` the share of states with a confidence bit, `where "
        "trusted` the RMS over the states dvf-rtd takes by default (no warming_up, frames_lost "
        "or outliers bit) and their share, `jerk` the "
        "largest jerk of the published surface, by differences at 1 kHz (the true heart's own "
        "is about 26 m/s^3). The goals are issue 25's, judged with the ECG: the forecast's RMS "
        f"and at least {FACTOR:g}x better than the held frame.\n\n"
        + markdown_table(
            [
                "modality",
                "ECG",
                "forecast RMS [mm]",
                "held [mm]",
                "linear [mm]",
                "held / forecast",
                "sigma [mm]",
                "flagged",
                "forecast RMS where trusted [mm] (share)",
                "jerk [m/s^3]",
                "goal [mm]",
            ],
            table,
        )
        + "\n\nWhat each source of error costs (with the ECG): the forecast's RMS with that "
        "source taken away, and by how much that lowers it; the last three add one instead, "
        "and their cost is what they add (a negative cost: within the seeds' spread). "
        "Registration: the touch procedure "
        "(dvf_rt.tracking.calibration.register_points) with the tip known to 0.1 mm and each "
        "touch seen to the modality's sigma; stamps: a pipeline stamping 10 ms late, without "
        "and with the latency calibration (estimate_stamp_offset on a known chirp).\n\n"
        + markdown_table(["modality", "case", "forecast RMS [mm]", "its cost [mm]"], budget)
        + "\n\nThe whole loop: `dvf-rt up --observe MODALITY` (the imaging peer, `dvf-rt track`, "
        "dvf-rtd with the virtual Omni's hand, over udpm), the TTE of the tool against the true "
        "surface, and against the tracker's own (what the daemon sees). With an arm `dvf-rt up` "
        "runs the tracker with a far lower jerk limit: the last two rows are the same run with "
        "each.\n\n"
        + markdown_table(
            ["modality", "tool", "TTE, true surface [mm]", "TTE, tracker's [mm]", "goal [mm]"],
            loop_rows,
        )
        + "\n\nA correction's blend-out (`dvf-rt track --jerk-limit`) trades the forecast's "
        "error for its smoothness: the published surface's acceleration (RMS over the run, "
        "beside the true heart's) and its largest jerk. An arm, whose joints are limited in "
        "acceleration and jerk, follows a smoother surface better; libfranka limits a Panda's "
        "Cartesian jerk to 6500 m/s^3 (rate_limiting.h). The last row is the tracker before "
        "the jerk limit: every correction blended out over 80 ms.\n\n"
        + markdown_table(
            [
                "modality",
                "blend-out",
                "forecast RMS [mm]",
                "acceleration RMS [m/s^2]",
                "true [m/s^2]",
                "largest jerk [m/s^3]",
            ],
            blend_rows,
        )
        + "\n\nWith the ECG, the prior of the beat in progress's interval is a sinusoid of the "
        "breath fitted to the last normal intervals (cardiac_phase.py): over the normal beats "
        f"of the {len(SEEDS)} seeds' truths ({PRIOR_SECONDS:g} s each) it errs by "
        f"{prior['fit']:.1f} ms RMS, the last interval by {prior['last']:.1f} ms.\n\n"
        "The tracker is Python (numpy), chosen by this measurement: its work per output "
        "tick, per frame and per R-wave, timed in process on this machine. A 1 kHz output "
        "leaves 1000 us a tick; a frame's or an R-wave's arrival adds its work to that tick.\n\n"
        + markdown_table(
            ["work", "p50 [us]", "p99 [us]", "max [us]"],
            [
                [w, f"{s['p50']:.0f}", f"{s['p99']:.0f}", f"{s['max']:.0f}"]
                for w, s in (
                    ("a tick", timing["tick"]),
                    ("a frame", timing["frame"]),
                    ("an R-wave", timing["r_wave"]),
                )
            ],
        )
        + "\n\n![tracking](tracking.png)\n"
    )
    plot(out / "tracking.png", 6.0 if short else 10.0)
    return rows + [["dvf-rt up", *r] for r in loops]


def plot(path: Path, at: float) -> None:
    """Three seconds of the ultrasound case from `at` [s]: the true top of the surface, the
    forecast, the held frame and the linear extrapolation."""
    from ..plot import pyplot, save_figure
    from ..tracking.heart_truth import HeartTruth
    from ..tracking.imaging import modality
    from ..tracking.scoring import run_tracking

    truth = HeartTruth(at + 3.0, seed=SEEDS[0])
    r = run_tracking(truth, modality("ultrasound"), seed=SEEDS[0] + 100)
    k = r.t >= at
    plt = pyplot()
    fig, (top, err) = plt.subplots(2, 1, figsize=(6.5, 4.5), sharex=True)
    top.plot(r.t[k], 1e3 * (r.true[k, 2] + r.true[k, 3]), "k", lw=1.5, label="true")
    for which, style in (("forecast", "C0"), ("held", "C1--"), ("linear", "C2:")):
        est = r.forecast[k, 0] if which == "forecast" else getattr(r, which)[k]
        top.plot(r.t[k], 1e3 * (est[:, 2] + est[:, 3]), style, lw=1, label=which)
        err.plot(r.t[k], 1e3 * r.error(which)[k], style, lw=1)
    top.set_ylabel("top of the surface [mm]")
    top.legend(fontsize=7, ncol=4)
    err.set_ylabel("error [mm]")
    err.set_xlabel("t [s]")
    top.set_title("3D ultrasound, 28 Hz, 70 ms, 0.3 mm per point; with the ECG", fontsize=9)
    save_figure(fig, path)
