"""An excitation read back from an LCM log: the device's joint samples and the motor torques
computed from each (device_command_t.seq names the sample), paired by seq."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import core
from ..channels import DEVICE_COMMAND_CHANNEL, JOINT_STATE_CHANNEL
from .identify import Refused

DEVICE_RATE = core.VirtualDevice.DEFAULTS["rate"]  # [Hz] a device samples at


def read_excitation(path: str | Path, rate: float = DEVICE_RATE, max_missing: float = 0.01,
                    joint_channel: str = JOINT_STATE_CHANNEL,
                    command_channel: str = DEVICE_COMMAND_CHANNEL):  # fmt: skip
    """(t [s], q [rad], tau [N m]) on the device's own clock, t = seq / rate, from the first
    sample with a command to the last; a sample or command missing by seq is filled from its
    neighbours (q linearly, tau held). Refused: no commands in the log, more than `max_missing`
    of either missing, or samples whose spacing says another rate."""
    from ..runlog import read_events

    joints, commands, utimes, n = {}, {}, [], None
    for channel, m in read_events(Path(path), {joint_channel, command_channel}):
        if channel == joint_channel:
            if n is None:
                n = m.num_joints
            if m.num_joints == n:
                joints[m.seq] = m.position
                utimes.append((m.seq, m.utime))
        elif m.num_joints > 0:
            commands[m.seq] = m.torque
    if not joints:
        raise Refused(f"{path}: no joint_state_t on {joint_channel}")
    if not commands:
        raise Refused(
            f"{path}: no device_command_t on {command_channel}: the motor torques are needed "
            "(record dvf-rt device --excite with its command channel)"
        )
    first = max(min(joints), min(commands))
    last = min(max(joints), max(commands))
    if last - first < 10:
        raise Refused(f"{path}: the joint samples and the commands hardly overlap")
    span = last - first + 1
    seq, ut = np.array(utimes, dtype=np.int64).T
    spacing = np.median(np.diff(ut) / np.maximum(np.diff(seq), 1)) * 1e-6
    if not 0.8 < spacing * rate < 1.25:
        raise Refused(
            f"{path}: samples {spacing * 1e3:.3g} ms apart, the device's rate of {rate:g} Hz "
            "says 1 / rate (give --rate)"
        )
    missing_q = span - sum(1 for s in joints if first <= s <= last)
    missing_u = span - sum(1 for s in commands if first <= s <= last)
    if max(missing_q, missing_u) > max_missing * span:
        raise Refused(
            f"{path}: {missing_q} joint samples and {missing_u} commands missing by seq of "
            f"{span} (at most {100 * max_missing:g} %)"
        )
    k = np.arange(first, last + 1)
    have = np.array([s in joints for s in k])
    q = np.array([joints[s] for s in k[have]], float)
    q = np.column_stack([np.interp(k, k[have], q[:, i]) for i in range(q.shape[1])])
    m = len(commands[next(iter(commands))])
    tau = np.zeros((span, q.shape[1]))
    held = np.zeros(m)
    for i, s in enumerate(k):
        held = np.asarray(commands.get(s, held), float)
        tau[i, :m] = held
    return (k - first) / rate, q, tau
