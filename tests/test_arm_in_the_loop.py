"""The fixture on a simulated arm through the bindings: the Panda's acceleration capacity
against a linear program (scipy), the fixture's goal on the arm's measured tool at 5 rad/s in
lockstep with all four joint limits checked on the logged commands by finite differences, and
the simulated arm's and the arm cycle's refusals and reflexes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from dvf_rt import core
from dvf_rt.arm import INSTRUMENT_X_ET, acceleration_capacity, load_panda, panda_ready
from dvf_rt.config import Scenario
from dvf_rt.metrics import summary

ARM = load_panda(INSTRUMENT_X_ET)


def capacity_by_lp(arm, q, d):
    J, X = arm.tool_jacobian(q), arm.tool_pose(q)
    target = np.concatenate([np.zeros(3), X[:3, :3].T @ (d / np.linalg.norm(d))])
    a = arm.acceleration
    res = linprog(
        np.r_[-1.0, np.zeros(arm.dof)],
        A_eq=np.column_stack([-target, J]),
        b_eq=np.zeros(6),
        bounds=[(0, None)] + [(-x, x) for x in a],
    )
    assert res.success
    return -res.fun


def test_the_acceleration_capacity_is_the_linear_programs_optimum():
    rng = np.random.default_rng(3)
    for _ in range(30):
        q = panda_ready() + rng.uniform(-0.4, 0.4, 7)
        d = rng.normal(size=3)
        assert acceleration_capacity(ARM, q, d) == pytest.approx(capacity_by_lp(ARM, q, d), 1e-7)
    with pytest.raises(ValueError, match="direction"):
        acceleration_capacity(ARM, panda_ready(), [0, 0, 0])


@pytest.fixture(scope="module")
def nominal():
    s = Scenario(robot="panda", w=5.0, k_p=20.0, feedforward="dft", duration=6.0)
    return s, s.run()


def test_the_fixture_on_the_arms_measured_tool_meets_its_goal_at_5_rad_s(nominal):
    """Issue 26's goal: TTE <= 0.02 mm at 5 rad/s (lockstep, the default 20 Hz servo), no
    reflex and no HOLD; the run is deterministic, so the bound is the goal itself."""
    s, run = nominal
    assert summary(run, settle=s.settle)["TTE"] <= 0.02e-3
    assert not run["reflex"].any()
    assert not (run["status"] & int(core.Status.HOLD)).any()


def test_every_joint_command_keeps_the_four_limits(nominal):
    """Positions from the measured joints; velocity, acceleration and jerk from the logged
    commands by differences at the haptic period (from rest): the limits the maker's driver
    enforces, checked apart from the solve's own bounds."""
    _, run = nominal
    dt = 1e-3
    qd = np.vstack([np.zeros((2, 7)), run["qd_cmd"]])
    qdd = np.diff(qd, axis=0) / dt
    jerk = np.diff(qdd, axis=0) / dt
    slack = 1 + 1e-9
    assert (run["q_arm"] >= ARM.lower).all() and (run["q_arm"] <= ARM.upper).all()
    assert (np.abs(qd) <= ARM.velocity * slack).all()
    assert (np.abs(qdd) <= ARM.acceleration * slack).all()
    assert (np.abs(jerk) <= ARM.jerk * slack).all()
    # the check can fail: the limits are reached in this run (the start's approach)
    assert np.abs(jerk).max(axis=0).max() > 0.5 * ARM.jerk.min()


def test_the_tool_is_the_arms_measured_one(nominal):
    _, run = nominal
    for k in (0, 1234, 5999):
        np.testing.assert_allclose(run["X_WT"][k], ARM.tool_pose(run["q_arm"][k]), atol=1e-12)


def test_the_simulated_arm_stops_on_a_command_past_its_limits():
    sim = core.ArmSim(ARM, panda_ready())
    sim.step(np.full(7, 0.2))  # 200 rad/s^2 in one period
    assert sim.reflex & core.ArmSim.REFLEXES["acceleration"]
    assert sim.reflex & core.ArmSim.REFLEXES["jerk"]
    for _ in range(300):
        sim.step(None)
    assert np.abs(sim.qd).max() < 1e-3
    sim.recover()
    assert sim.reflex == 0


def tte_mm(w: float, forecast: str) -> float:
    s = Scenario(robot="panda", w=w, k_p=20.0, feedforward="dft", control_rate=1000.0)
    s.duration, s.servo_forecast = 6.0, forecast
    return summary(s.run(), settle=s.settle)["TTE"] * 1e3


def test_the_forecast_through_the_servo_model_errs_less_than_a_perfect_servos():
    """dft with the model of the simulated servo (20 Hz, 1 ms) against dft as if the servo
    were perfect, at 5 rad/s, lockstep and deterministic: the model's delay alone (the
    commands waiting in the servo carry the pose) takes a quarter off, and the inverse on the
    feed-forward more. (At 20 rad/s the joints are at their limits for much of the run, and
    the model's effect there is the experiment's to report, docs/experiments/robot.md.)"""
    none5, delay5, full5 = (tte_mm(5.0, f) for f in ("none", "delay", "full"))
    assert delay5 < 0.75 * none5 and full5 < delay5, (none5, delay5, full5)


def test_bad_arm_configurations_are_refused():
    with pytest.raises(ValueError, match="bandwidth"):
        core.ArmServo(bandwidth=400.0)
    with pytest.raises(ValueError, match="delay"):
        core.ArmServo(delay=0.0005)
    with pytest.raises(ValueError, match="q0"):
        core.ArmSim(ARM, np.zeros(6))
    with pytest.raises(ValueError, match="not both"):
        core.RtCycle(core.Sphere([0, 0, 0], 0.015), np.eye(4), arm=ARM, arm_q0=panda_ready())
    cycle = core.RtCycle(core.Sphere([0, 0, 0], 0.015), arm=ARM, arm_q0=panda_ready())
    with pytest.raises(ValueError, match="q_arm"):
        cycle.update(q_arm=np.zeros(6))
    assert cycle.update().status & int(core.Status.ARM_STALE)
    with pytest.raises(ValueError, match="robot"):
        Scenario(robot="kuka").run()
    with pytest.raises(ValueError, match="servo_forecast"):
        Scenario(robot="panda", servo_forecast="half").run()
    with pytest.raises(ValueError, match="ServoModel.bandwidth"):
        core.ServoModel(bandwidth=-1.0)
    with pytest.raises(ValueError, match="servo model needs an arm"):
        core.RtCycle(
            core.Sphere([0, 0, 0], 0.015), np.eye(4), servo_model=core.ServoModel(delay=0.001)
        )
    with pytest.raises(ValueError, match="servo.delay must be a whole number"):
        core.RtCycle(
            core.Sphere([0, 0, 0], 0.015),
            arm=ARM,
            arm_q0=panda_ready(),
            servo_model=core.ServoModel(delay=0.0005),
        )
    with pytest.raises(ValueError, match="arm must run at haptic_rate"):
        core.simulate(
            core.Sphere([0, 0, 0], 0.015),
            duration=0.1,
            haptic_rate=500.0,
            control_rate=100.0,
            arm=ARM,
            arm_q0=panda_ready(),
        )


def test_the_fixture_driving_the_tool_into_a_workspace_face_stops_it_there_scaled_not_bent():
    """The Panda under its simulated servo (20 Hz, 1 ms), the sphere beating 5 mm at 5 rad/s
    2 mm under the tool, the box's face across its normal 1 mm toward it. For part of each beat
    the fixture drives the tool into the face: the twist is scaled (WORKSPACE) so that the
    measured tool, by the arm model's own forward kinematics, stays inside the box; the joints'
    twist stays on the law's line (J qd = arm_scale V, within rounding) unless TWIST_BENT says
    otherwise (the start's turn toward the normal); no reflex. The same run without the box
    goes through the face (the control)."""
    q0 = panda_ready()
    X0 = ARM.tool_pose(q0)
    n = X0[:3, :3] @ np.array([0.3, 0.0, 1.0])
    n /= np.linalg.norm(n)
    sphere = core.Sphere(X0[:3, 3] - 0.017 * n, 0.015, 0.005, 5.0)
    axis = int(np.argmax(np.abs(n)))
    side = -np.sign(n[axis])  # from the tool toward the sphere's centre
    face = X0[axis, 3] + side * 0.001
    lower, upper = X0[:3, 3] - 0.05, X0[:3, 3] + 0.05
    (upper if side > 0 else lower)[axis] = face
    box = core.Workspace(lower, upper)
    controller = core.ControllerConfig(k_p=20.0)
    deepest = {}
    for name, workspace in (("box", box), ("none", core.Workspace())):
        cycle = core.RtCycle(
            sphere,
            arm=ARM,
            arm_q0=q0,
            controller=controller,
            control_rate=1000.0,
            workspace=workspace,
        )
        sim = core.ArmSim(ARM, q0)
        scaled, depth = 0, -np.inf
        for _ in range(3000):
            out = cycle.update(q_arm=sim.measured_position)
            V = out.V_law_T
            if not out.status & int(core.Status.TWIST_BENT):  # the start's turn bends, said
                off = np.linalg.norm(out.V_cmd_T - out.arm_scale * V)
                assert off <= 1e-9 * (1 + np.linalg.norm(V)), (name, out.tick)
            scaled += bool(out.status & int(core.Status.WORKSPACE))
            sim.step(out.qd_arm)
            depth = max(depth, side * (ARM.tool_pose(sim.measured_position)[axis, 3] - face))
        assert sim.reflex == 0, name
        deepest[name] = (scaled, depth)
    scaled, depth = deepest["box"]
    assert scaled > 200 and depth < -0.3e-3, deepest  # inside, by about the 0.5 mm margin
    scaled, depth = deepest["none"]
    assert scaled == 0 and depth > 0.1e-3, deepest
