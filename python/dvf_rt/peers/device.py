"""The virtual PHANToM Omni as an LCM peer: what a driver for a real Omni publishes.

Contract (the README's "Device contract"): joint_state_t on DVF_JOINT_STATE at 1 kHz; six joints
base to stylus (waist, shoulder, elbow, yaw, pitch, roll) in the URDF's zero and sign; radians;
utime the wall clock at the sampling instant; seq +1 per sample; valid_mask bit i set when
joint i was read; velocity 0 when the device does not measure it."""

from __future__ import annotations

import numpy as np

from .. import core
from ..config import DEVICE_START
from ..device import load_model

HAND_STIFFNESS = 2.0  # [N/m] the operator's arm, as in simulate: keeps a scripted hand in reach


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
) -> int:
    """Step the virtual device under `profile` at `rate` Hz and publish its encoder readings
    until `duration` [s] (0: forever) or stop(); returns the number of samples sent. During each
    (start, length) [s] of `pauses` the device moves on but nothing is published: a stalled
    driver."""
    from .clock import Periodic, wall_utime

    model = load_model(urdf)
    device = core.VirtualDevice(model, DEVICE_START if q0 is None else q0, rate=rate, seed=seed)
    start = device.stylus_pose()[:3, 3]
    # The hand's wrench for one minute, repeated (every profile but noise is periodic in it).
    hand = profile.samples(60.0, rate)
    clock = Periodic(rate)
    seq = 0
    while not stop() and (duration <= 0 or clock.elapsed() < duration):
        stylus = device.stylus_pose()
        F = hand[seq % len(hand)].copy()
        F[3:] -= HAND_STIFFNESS * (stylus[:3, 3] - start)
        device.step(core.body_wrench(stylus, F))
        q, utime = device.measured(), wall_utime()
        t = clock.elapsed()
        if not any(start <= t < start + length for start, length in pauses):
            lc.publish(channel, joint_message(q, seq, utime).encode())
        seq += 1
        clock.wait()
    return seq
