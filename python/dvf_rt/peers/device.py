"""The virtual PHANToM Omni as an LCM peer: what a driver for a real Omni publishes.

Contract (docs/device.md): joint_state_t on DVF_JOINT_STATE at 1 kHz; six joints
base to stylus (waist, shoulder, elbow, yaw, pitch, roll) in the URDF's zero and sign; radians;
utime the wall clock at the sampling instant; seq +1 per sample; valid_mask bit i set when
joint i was read; velocity 0 when the device does not measure it."""

from __future__ import annotations

import sys
import time

import numpy as np

from .. import core
from ..channels import DEVICE_COMMAND_CHANNEL
from ..config import DEVICE_START
from ..device import DEFAULT_URDF, load_model


def joint_message(q: np.ndarray, seq: int, utime: int):
    from ..lcmtypes import joint_state_t

    msg = joint_state_t()
    msg.utime = utime
    msg.seq = seq
    msg.num_joints = len(q)
    msg.position = [float(x) for x in q]
    msg.velocity = [0.0] * len(q)
    msg.valid_mask = (1 << len(q)) - 1
    return msg


def command_message(tau: np.ndarray, seq: int, utime: int, joints: int):
    from ..lcmtypes import device_command_t

    msg = device_command_t()
    msg.utime = utime
    msg.seq = seq
    msg.num_joints = joints
    msg.torque = [float(x) for x in tau[:joints]]
    return msg


COMMAND_TIMEOUT = 0.02  # [s] a driver applies its own compensation when no command is fresher


class Commands:
    """The latest device_command_t heard on the bus, and when (the device contract): torques
    for the motors only (joints 1-3), clamped to their effort limits; one that does not decode
    or is not finite is refused (counted)."""

    def __init__(self, lc, channel: str, dof: int, effort: np.ndarray):
        from ..calibration.excitation import ACTUATED
        from ..lcmtypes import device_command_t

        self.tau, self.at = np.zeros(dof), -np.inf
        self.refused = 0

        def on_command(_channel, data):
            try:
                m = device_command_t.decode(data)
            except (ValueError, OSError):
                self.refused += 1
                return
            motors = min(m.num_joints, ACTUATED)
            if not all(np.isfinite(m.torque[:motors])):
                self.refused += 1
                return
            tau = np.zeros(dof)
            tau[:motors] = np.clip(m.torque[:motors], -effort[:motors], effort[:motors])
            self.tau, self.at = tau, time.monotonic()

        lc.subscribe(channel, on_command)

    def fresh(self, now: float):
        return self.tau if now - self.at <= COMMAND_TIMEOUT else None


def run_device(
    lc,
    channel: str,
    profile,
    rate: float,
    duration: float,
    stop,
    seed: int = 0,
    urdf=None,
    q0=None,
    pauses=(),
    unit=None,
    excite=None,
    nominal_urdf=None,
    command_channel: str = DEVICE_COMMAND_CHANNEL,
) -> int:
    """Step the virtual device under `profile` at `rate` Hz and publish its encoder readings
    until `duration` [s] (0: forever) or stop(); returns the number of samples sent. During each
    (start, length) [s] of `pauses` the device moves on but nothing is published: a stalled
    driver. `urdf` is the unit's model, `unit` its other VirtualDevice options (the driver's
    model file as "nominal"). The motors apply the latest device_command_t heard on
    `command_channel` while fresh; with `excite` (an excitation.Excitation) they track it
    instead from its start pose, the feed-forward by `nominal_urdf` (default: the shipped
    Omni), and every torque they applied is published there."""
    from ..calibration.excitation import ACTUATED, Tracker, joint_limits
    from ..oracle.device import chain
    from .clock import Periodic, wall_utime

    unit = dict(unit or {})
    model = load_model(urdf)
    if unit.get("nominal") is not None:
        unit["nominal"] = load_model(unit["nominal"])
    start_q = DEVICE_START if q0 is None else q0
    if excite is not None:
        start_q = excite.start()
    device = core.VirtualDevice(model, start_q, rate=rate, seed=seed, **unit)
    arm = core.OperatorArm(device.stylus_pose()[:3, 3])  # as simulate's
    # The hand's wrench for one minute, repeated (every profile but noise is periodic in it).
    hand = profile.samples(60.0, rate)
    commands = Commands(lc, command_channel, model.dof, joint_limits(urdf or DEFAULT_URDF).effort)
    tracker = None
    if excite is not None:
        nominal = str(nominal_urdf or DEFAULT_URDF)
        tracker = Tracker(excite, chain(nominal), joint_limits(nominal), rate)
    clock = Periodic(rate)
    seq = 0
    q = device.measured() if tracker is not None else None  # the sample the first torque uses
    while not stop() and (duration <= 0 or clock.elapsed() < duration):
        t = clock.elapsed()
        published = not any(s <= t < s + length for s, length in pauses)
        if tracker is not None:
            # sample seq is the state the torque is computed from and applied after; no hand
            utime = wall_utime()
            if published:
                lc.publish(channel, joint_message(q, seq, utime).encode())
            tau = tracker.torque(seq / rate, q)
            lc.publish(command_channel, command_message(tau, seq, utime, ACTUATED).encode())
            device.step(np.zeros(6), tau)
            q = device.measured()
        else:
            F_b = arm.stylus_wrench(hand[seq % len(hand)], device.stylus_pose())
            tau = commands.fresh(time.monotonic())  # stop() took what has arrived
            device.step(F_b) if tau is None else device.step(F_b, tau)
            q, utime = device.measured(), wall_utime()
            if published:
                lc.publish(channel, joint_message(q, seq, utime).encode())
        seq += 1
        clock.wait()
    if commands.refused:
        print(f"dvf-rt device: refused {commands.refused} device commands (undecodable or not "
              "finite)", file=sys.stderr)  # fmt: skip
    return seq
