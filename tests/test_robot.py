"""The fixture on a simulated arm through the daemon (issue 26): dvf-rtd and dvf-rt robot over
real udpm between real processes, each run in a network namespace of its own. The arm's
contract is Drake's: the daemon's commands decode with the drake wheel's own
lcmt_panda_command and keep the arm's four limits; the daemon takes the wheel's own
lcmt_panda_status. Replay reproduces an arm run bit for bit. A stalled arm driver, a blocked
arm and its user stop each give HOLD, saying why."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from conftest import HOST_STALL, ME, URL, Bus, assert_replayed_whole, holds_beyond_stalls

from dvf_rt.arm import INSTRUMENT_X_ET, load_panda
from dvf_rt.channels import ARM_COMMAND_CHANNEL, ARM_STATUS_CHANNEL, STATUS_CHANNEL
from dvf_rt.cli.up import arm_settings, option_value
from dvf_rt.codes import ARMED, HOLD
from dvf_rt.config import Scenario
from dvf_rt.replay import replay
from dvf_rt.runlog import load_run, read_events, run_summary

ARM = load_panda(INSTRUMENT_X_ET)


def up_robot(netns, tmp_path, duration, config=None):
    log = tmp_path / "run.lcm"
    cmd = [sys.executable, "-m", "dvf_rt.cli", "up", "--robot", "kdl", "--log", str(log)]
    cmd += ["--duration", str(duration), "--lcm-url", URL]
    if config is not None:
        path = tmp_path / "daemon.toml"
        path.write_text(config)
        cmd += ["--config", str(path)]
    done = subprocess.run(netns + cmd, capture_output=True, text=True, timeout=120)
    return done, log


def daemon_statuses(log):
    return [s for _, s in read_events(log, {STATUS_CHANNEL}) if s.component == "dvf-rtd"]


def logged(log, channel):
    import lcm

    return [e.data for e in lcm.EventLog(str(log), "r") if e.channel == channel]


def test_the_daemon_drives_the_simulated_panda_on_drakes_messages_and_replays_it(netns, tmp_path):
    """dvf-rt up --robot kdl at 5 rad/s (k_p 10, dft, the law at 1 kHz): ARMED throughout but
    for a host stall's HOLD, issue 26's 5 rad/s goal (0.02 mm) on the arm's measured tool,
    every joint command in the log decoded by drake's own class and within the four limits,
    the run replayed whole."""
    import drake

    done, log = up_robot(netns, tmp_path, 6)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "arm: ARMED" in done.stdout
    assert "reflex at" not in done.stdout  # the driver saw every command within its limits
    run = load_run(log)
    s = run_summary(run, settle=1.0, stall=HOST_STALL)
    print(f"TTE on the Panda's measured tool through the daemon {s['TTE'] * 1e3:.4f} mm")
    assert s["samples"] > 2000  # 1 kHz law, 2 s measured at least (a host stall restarts the count)
    assert s["TTE"] <= 0.02e-3
    assert holds_beyond_stalls(run) == []
    commands = [drake.lcmt_panda_command.decode(d) for d in logged(log, ARM_COMMAND_CHANNEL)]
    cycles = daemon_statuses(log)[-1].cycles
    assert len(commands) == cycles  # one per tick, none lost before the logger
    for m in commands:
        assert (m.num_joint_position, m.num_joint_velocity, m.num_joint_torque) == (0, 7, 0)
        assert m.control_mode_expected == drake.lcmt_panda_status.CONTROL_MODE_VELOCITY
    qd = np.vstack([np.zeros((2, 7)), [m.joint_velocity for m in commands]])
    qdd = np.diff(qd, axis=0) / 1e-3
    jerk = np.diff(qdd, axis=0) / 1e-3
    slack = 1 + 1e-9
    assert (np.abs(qd) <= ARM.velocity * slack).all()
    assert (np.abs(qdd) <= ARM.acceleration * slack).all()
    assert (np.abs(jerk) <= ARM.jerk * slack).all()
    assert np.abs(qd).max() > 0.01  # the arm did move
    statuses = logged(log, ARM_STATUS_CHANNEL)
    assert len(statuses) > 0.8 * cycles
    assert_replayed_whole(log, replay(log), at_least=3000)


HEART = """
[peers.env]
kind = "heart"

[controller]
k_p = 20.0
"""


def test_on_the_beating_heart_profile_the_arm_meets_its_goal(netns, tmp_path):
    """Issue 26's heart-profile goal, TTE <= 0.05 mm on the measured tool (k_p 20, dft, the
    law at 1 kHz), through the daemon: dvf-rt env's heart (72 beats/min, three harmonics,
    respiration), no HOLD but a host stall's, no reflex."""
    done, log = up_robot(netns, tmp_path, 8, HEART)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "reflex at" not in done.stdout
    run = load_run(log)
    s = run_summary(run, settle=1.0, stall=HOST_STALL)
    print(f"heart profile on the Panda's measured tool: TTE {s['TTE'] * 1e3:.4f} mm")
    assert s["samples"] > 3000  # 3 s measured at least (as above)
    assert s["TTE"] <= 0.05e-3
    assert holds_beyond_stalls(run) == []


# Run inside the test's namespace: dvf-rtd with the Panda on an open bus, fed the drake
# wheel's own lcmt_panda_status at 1 kHz for 1 s and then 2000 junk messages on the same
# channel; its last status's counts and its exit code printed.
DRAKE_STATUS = """
import json, random, subprocess, sys, time
import lcm, drake
from dvf_rt.cli.up import arm_settings
from dvf_rt.lcm_io import tool_path
from dvf_rt.lcmtypes import status_t
url, channel, status_channel, with_arm = sys.argv[1:5]
daemon = subprocess.Popen([str(tool_path("dvf-rtd")), "--lcm-url", url, "--set",
                           'security.keys=""', "--set", "run.duration=2.0",
                           *(arm_settings() if with_arm == "arm" else [])],
                          stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
lc = lcm.LCM(url)
last = []
lc.subscribe(status_channel, lambda c, d: last.append(status_t.decode(d)))
time.sleep(0.5)
q = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
for k in range(1000):
    m = drake.lcmt_panda_status()
    m.utime = time.time_ns() // 1000
    m.num_joints = 7
    m.joint_position = m.joint_position_desired = q
    m.joint_velocity = m.joint_velocity_desired = m.joint_acceleration_desired = [0.0] * 7
    m.joint_torque = m.joint_torque_desired = m.joint_torque_external = [0.0] * 7
    m.control_command_success_rate = 1.0
    m.robot_mode = m.kMove
    m.control_mode = m.CONTROL_MODE_VELOCITY
    lc.publish(channel, m.encode())
    lc.handle_timeout(1)
# then junk: random bytes, cut short, and a huge or negative joint count (lcm-gen's decoder
# would size every array from it)
rng = random.Random(5)
valid = m.encode()
m8 = drake.lcmt_panda_status.decode(valid)
m8.num_joints = 8
for name in ("joint_position", "joint_position_desired", "joint_velocity",
             "joint_velocity_desired", "joint_acceleration_desired", "joint_torque",
             "joint_torque_desired", "joint_torque_external"):
    setattr(m8, name, [0.0] * 8)
for k in range(2000):
    kind = k % 3
    if kind == 0:
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(0, 300)))
    elif kind == 1:
        data = valid[: rng.randrange(0, len(valid))]
    elif k % 6 == 2:
        n = rng.choice([0x40000000, 0x7FFFFFFF, -1, -(2 ** 31)])
        data = valid[:16] + n.to_bytes(4, "big", signed=True) + valid[20:]
    else:  # well formed and newer, but not the arm's 7 joints
        m8.utime = time.time_ns() // 1000
        data = m8.encode()
    lc.publish(channel, data)
    if k % 100 == 99:
        time.sleep(0.002)
daemon.wait(10)
while lc.handle_timeout(100) > 0:
    pass
s = [x for x in last if x.component == "dvf-rtd"][-1]
i = list(s.channel).index(channel)
print(json.dumps({"received": s.received[i], "dropped": s.dropped[i], "rejected": s.rejected[i],
                  "exit": daemon.returncode}))
"""


def drake_status_run(netns, with_arm: str) -> dict:
    done = subprocess.run(
        netns
        + [sys.executable, "-c", DRAKE_STATUS, URL, ARM_STATUS_CHANNEL, STATUS_CHANNEL, with_arm],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_the_daemon_takes_drakes_own_status_messages_and_counts_junk_among_them(netns):
    """Every arrival counted: the valid ones and the well-formed 8-joint ones received, the
    rest of the junk dropped (it does not decode, or its joint count is past what fits); an
    8-joint state drained as the newest is refused (not the arm's 7); the daemon runs to its
    end."""
    counts = drake_status_run(netns, "arm")
    print(counts)
    assert counts["exit"] == 0
    assert counts["received"] + counts["dropped"] == 3000  # every arrival counted
    # the 333 well-formed 8-joint ones decode (received); each drained newest is refused,
    # the others superseded within a tick (a sample stream's jitter: skipped, not refused)
    assert counts["dropped"] == 2000 - 333
    assert 0 < counts["rejected"] <= 333


def test_a_daemon_without_an_arm_does_not_hear_an_arms_channel(netns):
    """The proxy daemon does not subscribe to the arm's status: a Drake simulation's arm on
    the same bus is not counted among its inputs (its junk would count as refused in a row)."""
    counts = drake_status_run(netns, "none")
    assert counts == {"received": 0, "dropped": 0, "rejected": 0, "exit": 0}


FAULTS = """
[peers.robot]
pause = [[2.0, 0.3]]
block = [[3.5, 0.5]]
user-stop = [[5.0, 0.3]]
"""


def test_a_stalled_driver_a_blocked_arm_and_its_user_stop_each_give_hold(netns, tmp_path):
    """The arm peer stops publishing for 0.3 s at 2 s of its time; its joints are held still
    for 0.5 s at 3.5 s while the commands go on; its user stop is pressed for 0.3 s at 5 s:
    HOLD "arm state stale", then ARMED again; HOLD "arm parted" for the block; HOLD for the
    user stop, ARMED again once released; no limit reflex (the stop ramps keep the four
    limits); the run replays whole."""
    done, log = up_robot(netns, tmp_path, 7.5, FAULTS)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "reflex at" not in done.stdout
    steps = []
    for s in daemon_statuses(log):
        if not steps or steps[-1][1:] != (s.safety, s.reason):
            steps.append((s.utime, s.safety, s.reason))
    print("\n".join(f"{(u - steps[0][0]) / 1e6:7.3f} s {a} {r}" for u, a, r in steps))
    reasons = [(a, r) for _, a, r in steps]
    # each fault's in turn (a host stall's HOLD may come between them, with reasons of its own)
    stale = reasons.index((HOLD, "arm state stale"))
    assert (ARMED, "inputs fresh again") in reasons[stale:]
    parted = reasons.index(
        (HOLD, "arm parted from its command (blocked, or its servo lost)"), stale
    )
    stopped = reasons.index((HOLD, "arm stopped by its driver (reflex or user stop)"), parted)
    assert (ARMED, "inputs fresh again") in reasons[stopped:]
    # armed again after the last HOLD no host stall explains (the user stop's)
    run = load_run(log)
    last = holds_beyond_stalls(run)[-1]
    assert (run["safety"][run["t"] > last] == ARMED).any()
    assert_replayed_whole(log, replay(log), at_least=4000)


def test_the_arm_peer_killed_under_a_running_daemon_holds_it_until_a_new_one_publishes(
    netns, tmp_path
):
    """The arm's driver killed (SIGKILL) under a daemon started on its own, as a lab starts
    one beside a real arm's driver (no dvf-rt up to stop the rest): HOLD "arm state stale"
    within the stale limit, and the daemon runs on; a new driver started at its ready pose is
    followed (its wall-clock stamps go on): ARMED again once its state is fresh, with no limit
    reflex on the new arm."""
    log = tmp_path / "run.lcm"
    wall = ["--set", 'clocks.joint_state="wall"', "--set", 'clocks.environment="wall"']
    bus = Bus(
        netns, log, daemon_args=[*arm_settings(), "--set", "timing.control_rate=1000.0", *wall]
    )
    center = [option_value(float(x)) for x in Scenario(robot="panda").sphere_center()]
    bus.start(*ME, "env", "--lcm-url", URL, "--center", *center)
    bus.start(*ME, "device", "--lcm-url", URL)
    robot = [*ME, "robot", "--engine", "kdl", "--lcm-url", URL]
    first = bus.start(*robot)
    time.sleep(1.5)
    bus.arm()
    time.sleep(1.0)
    t_kill = bus.kill(first)
    time.sleep(0.5)
    second = bus.start(*robot)
    t_new = time.time()
    time.sleep(2.5)
    second.send_signal(signal.SIGINT)
    said = second.communicate(timeout=30)[0]
    daemon = bus.procs[1]
    bus.stop()
    assert daemon.returncode == 0
    assert "reflex at" not in said, said
    statuses = [(s.utime * 1e-6, s.safety, s.reason) for s in daemon_statuses(log)]
    before = [st for t, st, _ in statuses if t < t_kill]
    assert ARMED in before, statuses
    gone = [(t, st, why) for t, st, why in statuses if t_kill < t < t_new]
    held = [t for t, st, why in gone if st == HOLD and why == "arm state stale"]
    assert held, gone
    # the status says a transition at once: HOLD within the stale limit (20 ms) of the last
    # state, before the kill, or a host stall (at most 130 ms here) later
    assert held[0] - t_kill < 0.02 + 0.13, (held[0] - t_kill, gone)
    assert gone[-1][1] == HOLD, gone  # held until the new driver came
    after = [(st, why) for t, st, why in statuses if t > t_new]
    assert (ARMED, "inputs fresh again") in after, after
    print(f"arm peer killed: HOLD {1e3 * (held[0] - t_kill):.0f} ms after; a new one: ARMED again")


def test_up_refuses_a_robot_table_without_a_robot(tmp_path):
    path = tmp_path / "daemon.toml"
    path.write_text(FAULTS)
    done = subprocess.run(
        [sys.executable, "-m", "dvf_rt.cli", "up", "--config", str(path), "--lcm-url", URL],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2 and "no --robot" in done.stderr, done.stderr
    assert Path(path).exists()
