"""The heart tracker (issue 25): the truth it is scored against, its parts, its forecast against
the naive baselines, and its confidence under lost frames, outlier bursts, an ectopic beat and a
silent ECG, all in simulated time."""

import numpy as np
import pytest

from dvf_rt.tracking import tracker as T
from dvf_rt.tracking.calibration import estimate_stamp_offset, register_points
from dvf_rt.tracking.cardiac_phase import CardiacPhase
from dvf_rt.tracking.heart_truth import HeartTruth, cardiac_waveform
from dvf_rt.tracking.imaging import modality
from dvf_rt.tracking.scoring import misregistration, run_tracking
from dvf_rt.tracking.sphere_fit import fit_sphere
from dvf_rt.tracking.tracker import HeartTracker, TrackerConfig, _blend_length, _hermite_decay


@pytest.fixture(scope="module")
def truth():
    return HeartTruth(40.0, seed=2)  # an ectopic beat at 20.8 s


def test_the_truth_is_no_trackers_model(truth):
    # more harmonics than the tracker models: past its K they move the radius by more than a
    # fifth of the endoscope's goal (0.1 mm), at their peak
    theta = np.arange(2048) / 2048
    spectrum = np.fft.rfft(cardiac_waveform(theta, truth.harmonics)) / theta.size
    K = TrackerConfig().harmonics
    assert K < truth.harmonics
    past = np.zeros_like(spectrum)
    past[K + 1 : truth.harmonics + 1] = spectrum[K + 1 : truth.harmonics + 1]
    assert np.ptp(np.fft.irfft(past, theta.size)) * theta.size * truth.contraction > 0.02e-3
    spectrum = np.abs(spectrum)
    assert spectrum[truth.harmonics + 1 :].max() < 1e-9 * spectrum[1]
    # the rate varies with respiration and from beat to beat; systole keeps its length while
    # diastole takes the variation: the phase reaches systole's end a fixed time after each beat
    rr = np.diff(truth.r_waves)
    normal = ~(truth.ectopic[1:] | truth.ectopic[:-1])
    assert 0.03 < np.std(rr[normal]) / np.mean(rr[normal]) < 0.08
    theta_s = truth.systole * truth.heart_rate
    ends = [
        np.interp(np.floor(truth.phase(r + 1e-6)) + theta_s, truth.phase(truth.t), truth.t) - r
        for r in truth.r_waves[:-1]
    ]
    assert np.std(np.array(ends)[normal]) < 0.004  # [s]
    assert np.std(rr[normal] - np.array(ends)[normal]) > 5 * np.std(np.array(ends)[normal])
    # ectopic beats come premature and last until the compensatory pause ends
    assert truth.ectopic.any()
    i = np.flatnonzero(truth.ectopic)[0]
    assert rr[i - 1] < 0.75 * np.median(rr) and rr[i] > 1.2 * np.median(rr)


def test_a_sphere_fit_and_its_covariance_match_a_monte_carlo():
    rng = np.random.default_rng(4)
    c, r, sigma = np.array([0.01, -0.02, 0.03]), 0.012, 0.0003
    fits = []
    for _ in range(400):
        z = rng.uniform(np.cos(np.radians(60)), 1.0, 40)
        phi = rng.uniform(0, 2 * np.pi, 40)
        u = np.c_[np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z]
        x, cov = fit_sphere(c + r * u + sigma * rng.standard_normal((40, 3)), sigma)
        fits.append(x)
    fits = np.array(fits)
    np.testing.assert_allclose(fits.mean(0), np.r_[c, r], atol=3e-5)
    # the predicted 1-sigma of each parameter within 20 % of the spread of 400 fits
    np.testing.assert_allclose(np.sqrt(np.diag(cov)), fits.std(0), rtol=0.2)
    with pytest.raises(ValueError, match="expected"):
        fit_sphere(np.zeros((3, 3)), sigma)
    with pytest.raises(ValueError, match="no sphere"):  # coplanar points fix none
        fit_sphere(np.c_[rng.uniform(-0.01, 0.01, (10, 2)), np.zeros(10)], sigma)


def test_the_ecg_phase_keeps_systole_and_stretches_diastole():
    p = CardiacPhase(heart_rate=1.2, systole=0.3)
    p.add_r_wave(0.0)
    for L in (0.75, 0.9):
        # systole's phase does not depend on the interval; the beat ends at 1 (less the
        # saturation's c ln 2)
        assert p.theta(0.2, L)[0] == pytest.approx(0.2 * 1.2, abs=1e-12)
        assert p.theta(L, L)[0] == pytest.approx(1 - p.saturation * np.log(2), abs=1e-6)
        # rate and its change by central differences
        for t in (0.1, 0.3, 0.5, L - 0.01, L + 0.05):
            h = 1e-5
            th = [p.theta(t + d, L)[0] for d in (-h, 0.0, h)]
            _, rate, rate_dot = p.theta(t, L)
            assert rate == pytest.approx((th[2] - th[0]) / (2 * h), rel=1e-5, abs=1e-6)
            rates = [p.theta(t + d, L)[1] for d in (-h, h)]
            assert rate_dot == pytest.approx((rates[1] - rates[0]) / (2 * h), rel=1e-4, abs=1e-3)
    # a late beat waits in end-diastole
    assert p.theta(2.0, 0.8)[0] <= 1.0
    assert p.add_r_wave(0.8) is False
    assert p.add_r_wave(1.2) is True  # 0.4 s after a 0.8 s beat: premature


def test_the_next_interval_follows_respiration():
    # intervals that follow a sinusoid of the breath exactly (each its own middle's, at 0.23 Hz,
    # a searched rate): read back to well under the truth's noise (read at the middle the
    # typical interval puts it, not the beat's own: 0.2 ms off here)
    p, t, f = CardiacPhase(heart_rate=1.2), 0.0, 0.23
    for _ in range(15):
        p.add_r_wave(t)
        L = 0.83
        for _ in range(20):  # L = 0.83 (1 + 0.05 sin(2 pi f (t + L / 2))), by fixed point
            L = 0.83 * (1 + 0.05 * np.sin(2 * np.pi * f * (t + L / 2)))
        t += L
    assert p.predicted_interval() == pytest.approx(t - p.beats[-1], abs=0.5e-3)
    # on the truth's beats (its own noise, two variabilities, ectopic beats): against the last
    # interval, the predictor it replaced, over the normal beats that follow normal ones
    errors = {"fit": [], "last": []}
    for seed in (1, 2, 3):
        truth, p = HeartTruth(60.0, seed=seed), CardiacPhase(heart_rate=1.2)
        for k, r in enumerate(truth.r_waves[:-1]):
            p.add_r_wave(r)
            normal = not (truth.ectopic[k - 2 : k + 2].any() if k >= 2 else True)
            if k >= 14 and normal:
                true = truth.r_waves[k + 1] - r
                errors["fit"].append(p.predicted_interval() - true)
                errors["last"].append(r - truth.r_waves[k - 1] - true)
    rms = {k: np.sqrt(np.mean(np.square(v))) for k, v in errors.items()}
    assert rms["fit"] < 0.6 * rms["last"], rms


def test_a_correction_blends_out_to_its_acceleration():
    start = np.array([[1e-3], [0.02], [3.0]])  # value, rate, acceleration
    T_b = 0.04
    np.testing.assert_allclose(_hermite_decay(start, 0.0, T_b), start, atol=1e-15)
    np.testing.assert_allclose(_hermite_decay(start, T_b, T_b), 0.0, atol=0.0)
    near = _hermite_decay(start, T_b - 1e-6, T_b)[:, 0]
    assert abs(near[0]) < 1e-15 and abs(near[1]) < 1e-9 and abs(near[2]) < 1e-2
    for t in (0.005, 0.02, 0.035):
        h = 1e-6
        lo, mid, hi = (_hermite_decay(start, t + d, T_b)[:, 0] for d in (-h, 0.0, h))
        assert mid[1] == pytest.approx((hi[0] - lo[0]) / (2 * h), rel=1e-6)
        assert mid[2] == pytest.approx((hi[1] - lo[1]) / (2 * h), rel=1e-5)


def test_a_blend_out_is_the_shortest_that_keeps_its_jerk_within_the_limit():
    def peak_jerk(start, T):
        # the third derivative of the decay's value by differences of its acceleration
        t = np.linspace(0.0, T, 4001)
        acc = np.array([_hermite_decay(start, x, T)[2] for x in t])
        return float(np.max(np.abs(np.diff(acc, axis=0)) / (t[1] - t[0])))

    c = TrackerConfig()
    rng = np.random.default_rng(7)
    for _ in range(20):
        start = rng.standard_normal((3, 4)) * np.array([[2e-4], [5e-3], [0.2]])
        T = _blend_length(start, c)
        assert c.blend_min <= T <= c.blend
        if T < c.blend:
            assert peak_jerk(start, T) <= c.jerk_limit
    # a step in value alone: its jerk peaks at the start, 60 p / T^3, so no shorter T keeps it
    step = np.array([[1e-4], [0.0], [0.0]])
    T = _blend_length(step, c)
    assert T == pytest.approx((60 * 1e-4 / c.jerk_limit) ** (1 / 3), rel=2e-3)
    assert peak_jerk(step, 0.99 * T) > c.jerk_limit
    # a tiny correction takes the shortest blend-out; a huge one the longest
    assert _blend_length(1e-3 * step, c) == c.blend_min
    assert _blend_length(1e4 * step, c) == c.blend
    with pytest.raises(ValueError, match="jerk_limit"):
        HeartTracker(TrackerConfig(blend_min=0.3))


def continuity(run, settle):
    """Largest |p(k+1) - p(k) - (v(k) + v(k+1)) dt / 2| of the top over the run: a step in the
    published state shows as a jump; a smooth one is of order jerk dt^3."""
    k = run.t >= settle
    top = run.forecast[k, 0, 2] + run.forecast[k, 0, 3]
    v = run.forecast[k, 1, 2] + run.forecast[k, 1, 3]
    dt = np.diff(run.t[k])
    return float(np.max(np.abs(np.diff(top) - 0.5 * (v[1:] + v[:-1]) * dt)))


@pytest.mark.parametrize("name, goal, factor", [("ultrasound", 0.3, 5.0), ("endoscope", 0.15, 5.0)])
def test_the_forecast_beats_holding_and_extrapolating_and_is_smooth(truth, name, goal, factor):
    # ultrasound at issue 25's goal; the endoscope at what it reaches (its goal of 0.1 mm is
    # not met: docs/experiments/tracking.md)
    run = run_tracking(truth, modality(name), seed=5)
    fc, held, linear = (run.rms(w, 8.0) for w in ("forecast", "held", "linear"))
    assert fc <= goal * 1e-3
    assert held >= factor * fc and linear >= factor * fc
    # no step: value and rate agree from one millisecond to the next to well under a micron
    assert continuity(run, 8.0) < 2e-7
    # nothing flagged on a clean stretch, and the sigma it says is of the error's order
    assert np.mean(run.flags[run.t >= 8.0] != 0) < 0.1
    assert 0.5 * fc < np.nanmedian(run.sigma[run.t >= 8.0]) < 6 * fc


def test_lost_frames_are_said_and_cleared(truth):
    run = run_tracking(truth, modality("ultrasound"), seed=5, drops=[(30.0, 1.0)])
    lost = (run.flags & T.FRAMES_LOST) != 0
    c = TrackerConfig()
    # said once no frame came for frames_lost (the last frame before the gap arrived at about
    # 20 s + latency), cleared with the first frame after it
    first = run.t[lost & (run.t > 15)][0]
    assert 30.07 + c.frames_lost - 0.04 < first < 30.07 + c.frames_lost + 0.04
    assert not lost[(run.t > 31.2) & (run.t < 35)].any()


def test_an_outlier_burst_is_refused_and_said_and_not_followed(truth):
    run = run_tracking(
        truth, modality("ultrasound", outlier_rate=0.0), seed=5, outlier_bursts=[(30.0, 0.2)]
    )
    assert run.refused >= 5  # the burst's frames (0.2 s at 28 Hz), refused by the gate
    burst = (run.t > 30.1) & (run.t < 30.4)
    assert ((run.flags[burst] & T.OUTLIERS) != 0).any()
    # the forecast does not jump with the 5 mm displacement
    assert np.abs(run.error("forecast")[burst]).max() < 1.5e-3
    assert not (run.flags[(run.t > 31) & (run.t < 35)] & T.OUTLIERS).any()


@pytest.mark.parametrize("name", ["ultrasound", "endoscope"])
def test_a_displaced_first_frame_is_let_go(truth, name):
    # the first frame the tracker takes (the first after the first R-wave) is 5 mm off: it set
    # the levels, and the harmonics learnt against them go with them at the relock
    mod = modality(name, outlier_rate=0.0)
    start = truth.r_waves[0]
    run = run_tracking(truth, mod, seed=5, outlier_bursts=[(start, 1.0 / mod.rate)])
    assert run.outliers == 1
    assert run.rms("forecast", 15.0) < 2 * run_tracking(truth, mod, seed=5).rms("forecast", 15.0)
    assert np.mean(run.flags[run.t > 15.0] != 0) < 0.1  # trusted again


def test_an_ectopic_beat_is_said_while_it_lasts(truth):
    run = run_tracking(truth, modality("ultrasound"), seed=5)
    i = np.flatnonzero(truth.ectopic & (truth.r_waves > 10))[0]
    start, end = truth.r_waves[i], truth.r_waves[i + 1]
    ectopic = (run.flags & T.ECTOPIC) != 0
    assert ectopic[(run.t > start + 0.01) & (run.t < end)].all()
    assert not ectopic[(run.t > end + 2.5) & (run.t < end + 5)].any()
    assert not ectopic[(run.t > 8) & (run.t < start - 0.01)].any()


def test_a_silent_ecg_is_said(truth):
    run = run_tracking(truth, modality("ultrasound"), seed=5, ecg_drops=[(30.0, 4.0)])
    no_ecg = (run.flags & T.NO_ECG) != 0
    c = TrackerConfig()
    last = truth.r_waves[truth.r_waves < 30.0][-1]
    assert not no_ecg[(run.t > 8) & (run.t < last + c.ecg_lost - 0.01)].any()
    assert no_ecg[(run.t > last + c.ecg_lost + 0.01) & (run.t < 34.0)].all()


def test_registration_and_stamp_calibration_recover_what_they_estimate():
    rng = np.random.default_rng(6)
    X_IW = misregistration(0.1, np.radians(30), seed=6)
    p_W = rng.uniform(-0.02, 0.02, (8, 3))
    p_I = p_W @ X_IW[:3, :3].T + X_IW[:3, 3]
    X_WI, residual = register_points(p_W, p_I)
    np.testing.assert_allclose(X_WI @ X_IW, np.eye(4), atol=1e-12)
    assert residual < 1e-12
    noisy = p_I + 0.0003 * rng.standard_normal(p_I.shape)
    X_WI, residual = register_points(p_W, noisy)
    assert 0.0001 < residual < 0.0006
    assert np.linalg.norm((X_WI @ X_IW)[:3, 3]) < 0.0006
    with pytest.raises(ValueError, match="line"):
        register_points(np.outer(np.arange(4), [1.0, 0, 0]), np.outer(np.arange(4), [0, 1.0, 0]))
    t = np.arange(0.0, 10.0, 0.001)
    x = 0.01 * np.sin(2 * np.pi * (0.5 * t + 0.125 * t * t))
    t_a = np.arange(0.0, 10.0, 1 / 28)
    seen = np.interp(t_a, t, x) + 0.0003 * rng.standard_normal(len(t_a))
    assert estimate_stamp_offset(t, x, t_a + 0.023, seen) == pytest.approx(0.023, abs=0.001)


def test_a_tracker_refuses_a_bad_configuration():
    with pytest.raises(ValueError, match="harmonics"):
        HeartTracker(TrackerConfig(harmonics=0))
    with pytest.raises(ValueError, match="systole"):
        CardiacPhase(heart_rate=1.2, systole=0.9)
    with pytest.raises(ValueError, match="expected one of"):
        modality("mri")


def test_the_tracker_peer_runs_on_when_a_signal_interrupts_its_wait_for_messages():
    """LCM says a wait a signal interrupted with an OSError (lcm_handle_timeout() returned -1):
    the peer takes what has arrived at its next tick and stops when stop() says so, as on
    `dvf-rt up`'s SIGTERM (before, the peer died of it, exit 70, and up said so)."""
    from dvf_rt.peers.tracker import Registration, run_tracker

    class InterruptedBus:
        waits = 0

        def subscribe(self, _channel, _handler):
            return None

        def publish(self, _channel, _data):
            pass

        def handle_timeout(self, _ms):
            self.waits += 1
            if self.waits % 3 == 0:
                raise OSError("lcm_handle_timeout() returned -1")
            return 0

    bus = InterruptedBus()
    channels = {"observation": "OBS", "ecg": "ECG", "environment": "ENV"}
    done = run_tracker(bus, channels, TrackerConfig(), Registration(), 0.05, lambda: False, 1000.0)
    assert bus.waits > 20 and done["sent"] == 0  # every tick waited, no frame, nothing sent
