"""The simulated arm as an LCM peer: what drake-franka-driver publishes for a Panda.

Contract (docs/robot.md): Drake's lcmt_panda_status on PANDA_STATUS after each period (the
arm's measured joints, its servo's reference, its torques, robot_mode kMove or kReflex,
control_mode CONTROL_MODE_VELOCITY; utime the wall clock at the reading, robot_utime the arm's
own time); lcmt_panda_command on PANDA_COMMAND: joint velocities (num_joint_velocity = dof),
obeyed. Lockstep: the arm advances one period per command, and while none comes it repeats its
state every KEEP_ALIVE; paced: one period per tick of its own clock, the newest command held."""

from __future__ import annotations

import sys

import numpy as np

from .. import core

KEEP_ALIVE = 0.01  # [s] lockstep: the state is repeated this often while no command comes


def status_message(sim, utime: int):
    from ..lcmtypes import lcmt_panda_status as S

    m = S()
    m.utime = utime
    m.num_joints = len(sim.q)
    m.joint_position = [float(x) for x in sim.measured_position]
    m.joint_position_desired = [float(x) for x in sim.q_desired]
    m.joint_velocity = [float(x) for x in sim.qd]
    m.joint_velocity_desired = [float(x) for x in sim.qd_desired]
    m.joint_acceleration_desired = [float(x) for x in sim.qdd_desired]
    m.joint_torque = [float(x) for x in sim.torque]
    m.joint_torque_desired = [float(x) for x in sim.torque]
    m.joint_torque_external = [0.0] * m.num_joints
    m.control_command_success_rate = 1.0
    user = sim.reflex & core.ArmSim.REFLEXES["user_stop"]
    m.robot_mode = S.kUserStopped if user else S.kReflex if sim.reflex else S.kMove
    m.robot_utime = int(round(sim.time * 1e6))
    m.control_mode = S.CONTROL_MODE_VELOCITY
    return m


class Commands:
    """The joint velocity commands heard, in order, every one: the daemon catches up the ticks a
    host stall held back in one burst, and a command LCM's queue dropped would be a step in
    the stream the driver checks (a reflex). One that does not decode or is not of the arm's
    size is refused (counted)."""

    def __init__(self, lc, channel: str, dof: int):
        from ..lcm_io import subscribe
        from ..lcmtypes import lcmt_panda_command

        self.pending: list[np.ndarray] = []
        self.refused = 0

        def on_command(_channel, data):
            try:
                m = lcmt_panda_command.decode(data)
            except (ValueError, OSError):
                self.refused += 1
                return
            if m.num_joint_velocity != dof or len(m.joint_velocity) != dof:
                self.refused += 1
                return
            self.pending.append(np.array(m.joint_velocity, float))

        subscribe(lc, channel, on_command)

    def take(self) -> list[np.ndarray]:
        out, self.pending = self.pending, []
        return out


def run_robot(
    lc,
    channel,
    command_channel,
    arm,
    q0,
    servo,
    lockstep,
    duration,
    stop,
    pauses=(),
    blocks=(),
    user_stops=(),
) -> int:
    """The arm at q0 under `servo` (core.ArmServo), publishing its state on `channel` and
    obeying joint velocities from `command_channel`, until `duration` [s] of its own time
    (0: forever) or stop(); returns the periods it ran. Lockstep: one period per command;
    else paced at the servo's rate. Faults, each (start, length) [s] of its own time: during
    `pauses` it moves on but publishes nothing (a stalled driver); during `blocks` it stays
    where it is (an obstacle) and says so in nothing but its joints; during `user_stops` its
    user stop is pressed (robot_mode kUserStopped), and released at the end (the driver's
    error recovery)."""
    from .clock import Periodic, wall_utime

    sim = core.ArmSim(arm, q0, servo)
    commands = Commands(lc, command_channel, arm.dof)
    reflexes = 0

    def within(spans) -> bool:
        return any(at <= sim.time < at + length for at, length in spans)

    def publish() -> None:
        if not within(pauses):
            lc.publish(channel, status_message(sim, wall_utime()).encode())

    def step(qd) -> None:
        nonlocal reflexes
        was = sim.reflex
        sim.blocked = within(blocks)
        user = core.ArmSim.REFLEXES["user_stop"]
        if within(user_stops) and not sim.reflex & user:
            sim.stop_by_user()
            print(f"dvf-rt robot: user stop pressed at {sim.time:.3f} s", flush=True)
        elif sim.reflex & user and not within(user_stops):
            sim.recover()
            was = 0
            print(f"dvf-rt robot: user stop released at {sim.time:.3f} s", flush=True)
        sim.step(qd)
        if sim.reflex and not was and not sim.reflex & user:
            reflexes += 1
            names = [n for n, bit in core.ArmSim.REFLEXES.items() if sim.reflex & bit]
            print(f"dvf-rt robot: reflex at {sim.time:.3f} s: {', '.join(names)}", flush=True)
        publish()

    def done() -> bool:
        return stop() or (duration > 0 and sim.time >= duration)

    def handle(ms: int) -> int:  # a signal interrupts the wait: nothing handled
        try:
            return lc.handle_timeout(ms)
        except OSError:
            return 0

    publish()
    if lockstep:
        while not done():
            if handle(int(KEEP_ALIVE * 1e3)) <= 0:
                publish()
            for qd in commands.take():
                step(qd)
    else:
        clock = Periodic(servo.rate)
        newest = None
        while not done():
            while handle(0) > 0:
                pass
            got = commands.take()
            newest = got[-1] if got else newest
            step(newest)
            clock.wait()
    if commands.refused:
        print(f"dvf-rt robot: refused {commands.refused} commands (undecodable or not of "
              f"{arm.dof} joint velocities)", file=sys.stderr)  # fmt: skip
    return int(round(sim.time * servo.rate))
