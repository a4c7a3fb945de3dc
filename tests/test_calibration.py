"""Device calibration: the regressor against two independent dynamics, the base parameters,
the URDF round trip, known offsets recovered from an excitation, refusals, and the chain
dvf-rt device --excite -> LCM log -> dvf-rt calibrate between real processes."""

from __future__ import annotations

import functools
import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dvf_rt import core
from dvf_rt.calibration import excitation as ex
from dvf_rt.calibration import identify as idf
from dvf_rt.calibration.regressor import links_from, parameters, regressor
from dvf_rt.calibration.urdf import write_urdf
from dvf_rt.config import DEVICE_START
from dvf_rt.device import DEFAULT_URDF, load_model, perturbed_urdf
from dvf_rt.oracle.device import chain, friction_torque, rne

URL = "udpm://239.255.76.67:7667?ttl=0"
DVF = [sys.executable, "-m", "dvf_rt.cli"]
G = np.array([0.0, 0.0, -9.81])
NOMINAL = chain(DEFAULT_URDF)
LIMITS = ex.joint_limits(DEFAULT_URDF)


def states(count, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(LIMITS.lower, LIMITS.upper, (count, 6))
    return q, rng.normal(0, 2, (count, 6)), rng.normal(0, 20, (count, 6))


def test_the_regressor_times_the_parameters_is_newton_euler_and_kdl(tmp_path):
    unit = perturbed_urdf(tmp_path / "unit.urdf", friction=1.3, spread=0.3, seed=5)
    links, model = chain(unit), load_model(unit)
    q, qd, qdd = states(40, 1)
    tau = regressor(links, q, qd, qdd) @ parameters(links)
    oracle = np.array([rne(links, *s, G) + friction_torque(links, s[1]) for s in zip(q, qd, qdd)])
    kdl = np.array(
        [
            model.mass_matrix(a) @ c + model.coriolis(a, b) + model.gravity(a)
            + model.friction_torque(b)
            for a, b, c in zip(q, qd, qdd)
        ]
    )  # fmt: skip
    scale = np.abs(oracle).max()
    assert np.abs(tau - oracle).max() < 1e-12 * scale
    assert np.abs(tau - kdl).max() < 1e-10 * scale


def test_the_base_parameters_carry_everything_the_torques_depend_on():
    base = idf.base_parameters(NOMINAL)
    rng = np.random.default_rng(2)
    theta = rng.normal(size=12 * 6)  # any theta, physical or not
    q, qd, qdd = states(50, 3)  # states the QR never saw
    Y = regressor(NOMINAL, q, qd, qdd)
    assert np.allclose(Y @ theta, Y[:, :, base.columns] @ (base.K @ theta), rtol=0, atol=1e-10)
    assert len(base.columns) < 12 * 6  # the chain hides some combinations
    # every column left out is a combination of the kept ones: none is independent
    Y = Y.reshape(-1, 72)
    norms = np.linalg.norm(Y, axis=0)
    Y = Y[:, norms > 1e-12 * norms.max()]  # a column of rounding errors moves nothing
    assert np.linalg.matrix_rank(Y / np.linalg.norm(Y, axis=0), tol=1e-9) == len(base.columns)


def test_a_calibration_survives_its_urdf(tmp_path):
    unit = chain(perturbed_urdf(tmp_path / "unit.urdf", friction=0.7, spread=0.2, seed=4))
    out = write_urdf(DEFAULT_URDF, unit, tmp_path / "cal.urdf", "test")
    assert np.allclose(parameters(chain(out)), parameters(unit), rtol=1e-14, atol=1e-18)
    back = links_from(parameters(unit), NOMINAL)
    assert np.allclose(parameters(back), parameters(unit), rtol=1e-12, atol=1e-18)
    load_model(out)  # the C++ model reads it too
    assert "test" in out.read_text()


def excitation_run(unit_urdf, duration=60.0, swing=0.6, period=10.0, seed=0, **unit):
    e = ex.design(DEFAULT_URDF, DEVICE_START, period=period, swing=swing, seed=seed)
    device = core.VirtualDevice(load_model(unit_urdf), e.start(), rate=1000.0, seed=1, **unit)
    tracker = ex.Tracker(e, NOMINAL, LIMITS, 1000.0)
    return ex.record(device, tracker, duration, 1000.0)


@functools.cache
def calibrated(tmp: str):
    """A unit off the model (links +-15 %, friction +20 %) calibrated on 60 s."""
    unit = perturbed_urdf(Path(tmp) / "unit.urdf", friction=1.2, spread=0.15, seed=3)
    t, q, tau = excitation_run(unit)
    cal = idf.fit(idf.average_periods(t, q, tau, 10.0), NOMINAL, LIMITS)
    return unit, cal


@pytest.fixture(scope="module")
def calibration(tmp_path_factory):
    return calibrated(str(tmp_path_factory.mktemp("calibration")))


def test_known_offsets_are_recovered_within_their_intervals(calibration):
    unit, cal = calibration
    true = cal.base.K @ parameters(chain(unit))
    lo, hi = cal.interval()
    ident = cal.identified
    assert ident.sum() >= 15, cal.notes
    covered = (lo <= true) & (true <= hi)
    # 95 % intervals: about one in twenty may miss; more than two of these is a bias
    assert (~covered[ident]).sum() <= 2, [
        cal.base.names[j] for j in np.flatnonzero(ident & ~covered)
    ]
    # the offsets put in: friction +20 % on the actuated joints, to 1 %
    for name in ("b1", "b2", "b3", "f_c1", "f_c2", "f_c3"):
        j = cal.base.names.index(name)
        assert ident[j] and abs(cal.beta[j] / cal.beta_nominal[j] - 1.2) < 0.012, name
    # every offset far past the errors (over 30 of them) is at least 10x smaller after
    offset = np.abs(true - cal.beta_nominal)
    moved = ident & (offset > 30 * cal.stderr)
    assert moved.sum() >= 10
    assert np.all(np.abs(cal.beta - true)[moved] < 0.1 * offset[moved])


def test_the_calibrated_model_is_physical_and_removes_the_phantom_hand(calibration, tmp_path):
    unit, cal = calibration
    assert idf.physical(cal.theta, 6)
    out = write_urdf(DEFAULT_URDF, links_from(cal.theta, NOMINAL), tmp_path / "c.urdf", "t")
    model, calm, true = load_model(), load_model(out), load_model(unit)

    def phantom(estimator_model, compensation_model):
        device = core.VirtualDevice(
            true, DEVICE_START, seed=0, compensation="nominal", nominal=compensation_model
        )
        run = device.run(core.WrenchProfile("none"), 0.5)
        est = core.WrenchEstimator(estimator_model, mode="observer")
        F = np.array(
            [(est.push(t, q), est.estimate(t).F_S)[1] for t, q in zip(run["t"], run["q_meas"])]
        )
        return np.sqrt(np.mean(np.sum(F[50:, 3:] ** 2, 1)))

    before, after = phantom(model, model), phantom(calm, calm)
    assert before > 10e-3  # [N] the shipped URDF's gravity is off by that much
    assert after < 5e-3, (before, after)


def test_a_held_out_excitation_is_predicted_better_than_by_the_nominal_model(calibration):
    unit, cal = calibration
    t, q, tau = excitation_run(unit, duration=30.0, seed=7)  # another trajectory
    held = idf.average_periods(t, q, tau, 10.0)
    err, rms = idf.predict(cal.theta, held, NOMINAL, LIMITS)
    nominal, _ = idf.predict(cal.nominal, held, NOMINAL, LIMITS)
    assert np.all(err < 0.2 * nominal), (err, nominal)
    assert np.all(err < 0.05 * rms)


def test_a_log_that_hardly_moves_the_joints_is_refused(tmp_path):
    t, q, tau = excitation_run(DEFAULT_URDF, duration=30.0, swing=0.03)
    p = idf.average_periods(t, q, tau, 10.0)
    with pytest.raises(idf.Refused, match="joint 3 swings over 2.7 % of its range"):
        idf.fit(p, NOMINAL, LIMITS)
    # moved enough but too little to tell the parameters apart: refused by what it excites
    with pytest.raises(idf.Refused, match="excites 8 of the 48 base parameters"):
        idf.fit(p, NOMINAL, LIMITS, min_swing=0.0)


def test_a_log_that_does_not_repeat_at_the_period_is_refused():
    t, q, tau = excitation_run(DEFAULT_URDF, duration=30.0)
    with pytest.raises(idf.Refused, match="do not repeat every 7"):
        idf.average_periods(t, q, tau, 7.0)
    with pytest.raises(idf.Refused, match="at least 3 needed"):
        idf.average_periods(t[:15000], q[:15000], tau[:15000], 10.0)


def test_calibrate_refuses_bad_options_by_their_flag(tmp_path):
    def calibrate(*argv):
        r = subprocess.run(
            [sys.executable, "-m", "dvf_rt.cli", "calibrate", *argv],
            capture_output=True,
            text=True,
        )
        return r.returncode, r.stderr

    log = tmp_path / "x.lcm"
    log.write_bytes(b"")
    assert calibrate(str(tmp_path / "none.lcm"), "--out", "a.urdf") == (
        2,
        f"dvf-rt calibrate: log {tmp_path / 'none.lcm'}: no such file\n",
    )
    code, err = calibrate(str(log), "--out", str(tmp_path / "a.toml"))
    assert code == 2 and "expected a .urdf file" in err
    code, err = calibrate(str(log), "--out", str(tmp_path / "a.urdf"), "--period", "nan")
    assert code == 2 and "--period nan: must be finite and > 0" in err
    code, err = calibrate(str(log), "--out", str(tmp_path / "a.urdf"))
    assert code == 3 and "no joint_state_t" in err


def test_the_excited_device_on_the_bus_calibrates_from_its_log(tmp_path, netns):
    """dvf-rt device --excite and lcm-logger as processes over udpm; the log's commands answer
    its joint samples one to one; dvf-rt calibrate recovers the unit from it."""
    unit = perturbed_urdf(tmp_path / "unit.urdf", friction=1.2, spread=0.15, seed=3)
    log = tmp_path / "excite.lcm"
    logger = subprocess.Popen(netns + ["/usr/bin/lcm-logger", f"--lcm-url={URL}", str(log)])
    time.sleep(0.5)
    device = subprocess.run(
        netns + DVF + ["device", "--excite", "--urdf", str(unit), "--period", "5",
                       "--duration", "40", "--lcm-url", URL],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    time.sleep(0.3)
    logger.send_signal(signal.SIGINT)
    logger.wait(10)
    assert device.returncode == 0, device.stderr
    from dvf_rt.calibration.log import read_excitation

    t, q, tau = read_excitation(log)
    # every sample the device sent is in the log (a loaded host sends fewer than 1 kHz: the
    # device's time is its sample count); at least three periods to settle one and fit two
    sent = int(re.search(r"sent (\d+) joint samples", device.stdout).group(1))
    assert len(t) == sent and sent > 3 * 5000
    assert np.all(tau[:, 3:] == 0) and np.abs(tau[:, :3]).max() > 0.01
    r = subprocess.run(
        DVF + ["calibrate", str(log), "--period", "5", "--out", str(tmp_path / "cal.urdf"),
               "--json", str(tmp_path / "cal.json")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "base parameters" in r.stdout and (tmp_path / "cal.urdf").is_file()
    report = json.loads((tmp_path / "cal.json").read_text())
    by_name = {p["name"]: p for p in report["base_parameters"]}
    for name in ("b2", "b3", "f_c2", "f_c3"):
        assert by_name[name]["identified"]
        assert abs(by_name[name]["value"] / by_name[name]["nominal"] - 1.2) < 0.02, name
    load_model(tmp_path / "cal.urdf")


OBEY = """
import json, subprocess, sys, time
import lcm
from dvf_rt.lcmtypes import device_command_t, joint_state_t
URL = sys.argv[1]
lc = lcm.LCM(URL)
seen = []
lc.subscribe("DVF_JOINT_STATE", lambda c, d: seen.append(joint_state_t.decode(d).position[0]))
device = subprocess.Popen(
    [sys.executable, "-m", "dvf_rt.cli", "device", "--wrench", "none", "--duration", "2.5",
     "--lcm-url", URL], stdout=subprocess.PIPE, text=True)
assert device.stdout.readline().strip() == "dvf-rt device: ready"
def listen(seconds, command=None):
    t0 = time.monotonic()
    while time.monotonic() - t0 < seconds:
        if command is not None:
            command.utime, command.seq = int(time.time() * 1e6), command.seq + 1
            lc.publish("DVF_DEVICE_COMMAND", command.encode())
        lc.handle_timeout(1)
    return seen[-1]
rest = listen(0.4)
cmd = device_command_t()
cmd.num_joints, cmd.torque = 3, [0.02, 0.0, 0.0]
turned = listen(0.3, cmd)
k = len(seen)
t0 = time.monotonic()  # then 0.6 s of the device's own time (its samples), however late it runs
while len(seen) < k + 600 and time.monotonic() - t0 < 5.0:
    lc.handle_timeout(10)
print(json.dumps({"rest": rest, "turned": turned, "peak": max(seen[k - 50:]), "last": seen[-1]}))
device.wait(10)
"""


def test_the_virtual_device_obeys_motor_torques_while_they_are_fresh(netns):
    """The device contract's device_command_t: a torque on the waist turns it while commands
    come; once they stop the driver's own compensation is back and the simulated operator's
    arm (a 2 N/m spring to the start) turns it back, where the torque would have driven it
    on into its limit."""
    r = subprocess.run(
        netns + [sys.executable, "-c", OBEY, URL], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, r.stderr
    x = json.loads(r.stdout)
    assert x["turned"] - x["rest"] > 0.02, x  # [rad] the waist turned the torque's way
    assert x["last"] < x["peak"] - 0.05, x  # [rad] on its way back


def test_commanded_motor_torques_replace_the_compensation():
    """VirtualDevice.step(F, tau_m): the motors apply tau_m instead of the driver's gravity
    compensation; zero torque is the passive unit exactly, a constant torque turns the joint
    its way, and a torque that is not finite or not one per joint is refused by name."""
    model = load_model()
    commanded = core.VirtualDevice(model, DEVICE_START, seed=0)
    passive = core.VirtualDevice(model, DEVICE_START, seed=0, compensation="none")
    pushed = core.VirtualDevice(model, DEVICE_START, seed=0)
    zero, push = np.zeros(6), np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    push[0] = 0.01
    for _ in range(200):
        commanded.step(np.zeros(6), zero)
        passive.step(np.zeros(6))
        pushed.step(np.zeros(6), push + model.gravity(pushed.q))
    assert np.array_equal(commanded.q, passive.q) and np.array_equal(commanded.qd, passive.qd)
    assert pushed.q[0] - DEVICE_START[0] > 1e-3
    with pytest.raises(ValueError, match="tau_m: expected shape \\(6,\\)"):
        commanded.step(np.zeros(6), np.zeros(3))
    with pytest.raises(ValueError, match="tau_m"):
        commanded.step(np.zeros(6), np.full(6, np.nan))
