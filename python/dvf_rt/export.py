"""A daemon run's log as tables: one per message stream (proxy states, the daemon's status,
environment states, joint samples), one row per message, one column per value, each named
with its unit ("p_WT_x [m]"). `tables(LOG)` gives numpy columns; `dvf-rt export` writes them
as CSV or Parquet (pandas, pyarrow)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import core
from .channels import ENVIRONMENT_CHANNEL, JOINT_STATE_CHANNEL, PROXY_STATE_CHANNEL, STATUS_CHANNEL
from .runlog import message_types, read_events

# twists (omega [rad/s], v [m/s]) and wrenches (m [N m], f [N]): rotation first (MATH.md)
TWIST = (
    ("wx", "rad/s"),
    ("wy", "rad/s"),
    ("wz", "rad/s"),
    ("vx", "m/s"),
    ("vy", "m/s"),
    ("vz", "m/s"),
)
WRENCH = (("mx", "N m"), ("my", "N m"), ("mz", "N m"), ("fx", "N"), ("fy", "N"), ("fz", "N"))
XYZ_M = (("x", "m"), ("y", "m"), ("z", "m"))
QUAT = (("w", "-"), ("x", "-"), ("y", "-"), ("z", "-"))

# proxy_state_t: (field, components or None for a scalar, unit of a scalar)
PROXY_STATE = (
    ("utime", None, "us"),
    ("seq", None, "-"),
    ("run_id", None, "-"),
    ("tick", None, "-"),
    ("t", None, "s"),
    ("safety", None, "-"),
    ("status", None, "-"),
    ("p_WT", XYZ_M, None),
    ("quat_WT", QUAT, None),
    ("p_WD", XYZ_M, None),
    ("quat_WD", QUAT, None),
    ("e_p", None, "m"),
    ("e_r", None, "rad"),
    ("F_T", WRENCH, None),
    ("V_WD", TWIST, None),
    ("V_adm_T", TWIST, None),
    ("V_fb_T", TWIST, None),
    ("V_ff_T", TWIST, None),
    ("V_cmd_T", TWIST, None),
)
# status_t of the daemon
STATUS = (
    ("utime", None, "us"),
    ("seq", None, "-"),
    ("run_id", None, "-"),
    ("safety", None, "-"),
    ("reason", None, "-"),
    ("cycles", None, "-"),
    ("overruns", None, "-"),
    ("hold_episodes", None, "-"),
    ("max_latency", None, "s"),
    ("window", None, "s"),
    ("wake_p50", None, "s"),
    ("wake_p99", None, "s"),
    ("compute_p50", None, "s"),
    ("compute_p99", None, "s"),
    ("compute_max", None, "s"),
    ("message", None, "-"),
)
# environment_t's parameters by kind (lcm_types/environment_t.lcm): (name, unit)
ENVIRONMENT = {
    "sphere": (("cx", "m"), ("cy", "m"), ("cz", "m"), ("radius", "m")),
    "plane": (("px", "m"), ("py", "m"), ("pz", "m"), ("nx", "-"), ("ny", "-"), ("nz", "-")),
    "ellipsoid": (
        *(("cx", "m"), ("cy", "m"), ("cz", "m")),
        *(("ax", "m"), ("ay", "m"), ("az", "m")),
        *(("qw", "-"), ("qx", "-"), ("qy", "-"), ("qz", "-")),
    ),
    "circle": (
        *(("cx", "m"), ("cy", "m"), ("cz", "m")),
        *(("nx", "-"), ("ny", "-"), ("nz", "-")),
        ("radius", "m"),
    ),
}


def rate_unit(unit: str, order: int) -> str:
    """The unit of the order-th time derivative of a value in `unit`."""
    if order == 0:
        return unit
    per = "1/s" if unit == "-" else f"{unit}/s"
    return per if order == 1 else per.replace("/s", "/s^2")


def columns_of(messages: list, spec) -> dict[str, np.ndarray]:
    out = {}
    for field, parts, unit in spec:
        values = [getattr(m, field) for m in messages]
        if parts is None:
            out[f"{field} [{unit}]"] = np.array(values)
        else:
            block = np.array(values, float).reshape(len(messages), len(parts))
            for i, (name, part_unit) in enumerate(parts):
                out[f"{field}_{name} [{part_unit}]"] = block[:, i]
    return out


def environment_tables(messages: list) -> dict[str, dict[str, np.ndarray]]:
    """One table per environment kind in the log ("environment" when there is one kind);
    messages that the daemon could not have used (an unknown kind, a wrong parameter count)
    are left out."""
    names = {code: (name, n) for name, (code, n) in core.environment_kinds().items()}
    by_kind: dict[str, list] = {}
    for m in messages:
        name, n = names.get(m.kind, (None, None))
        if name is not None and m.num_params == n:
            by_kind.setdefault(name, []).append(m)
    out = {}
    for kind, ms in by_kind.items():
        cols = {
            "utime [us]": np.array([m.utime for m in ms]),
            "seq [-]": np.array([m.seq for m in ms]),
            "t_env [s]": np.array([m.t_env for m in ms]),
        }
        for order, field in enumerate(("params", "dparams", "ddparams")):
            block = np.array([getattr(m, field) for m in ms], float)
            for i, (name, unit) in enumerate(ENVIRONMENT[kind]):
                prefix = "d" * order
                cols[f"{prefix}{name} [{rate_unit(unit, order)}]"] = block[:, i]
        out["environment" if len(by_kind) == 1 else f"environment_{kind}"] = cols
    return out


def joint_table(messages: list) -> dict[str, np.ndarray]:
    counts = [m.num_joints for m in messages]
    n = max(set(counts), key=counts.count)  # the device's; anything else is not its sample
    ms = [m for m in messages if m.num_joints == n]
    cols = {"utime [us]": np.array([m.utime for m in ms]), "seq [-]": np.array([m.seq for m in ms])}
    for i in range(n):
        cols[f"position_{i} [rad]"] = np.array([m.position[i] for m in ms])
    for i in range(n):
        cols[f"velocity_{i} [rad/s]"] = np.array([m.velocity[i] for m in ms])
    cols["valid_mask [-]"] = np.array([m.valid_mask for m in ms])
    return cols


def tables(path: Path) -> dict[str, dict[str, np.ndarray]]:
    """The log's tables, {name: {column: values}}, each in the order the messages were
    logged: proxy_state, status (the daemon's heartbeat), environment, joint_state; a stream
    with no message in the log has no table. ValueError for a log with no daemon output."""
    streams: dict[str, list] = {channel: [] for channel in message_types()}
    for channel, m in read_events(Path(path)):
        streams[channel].append(m)
    daemon = [m for m in streams[STATUS_CHANNEL] if m.component == "dvf-rtd"]
    if not streams[PROXY_STATE_CHANNEL] and not daemon:
        raise ValueError(f"{path}: no proxy_state_t or daemon status in the log")
    out = {}
    if streams[PROXY_STATE_CHANNEL]:
        out["proxy_state"] = columns_of(streams[PROXY_STATE_CHANNEL], PROXY_STATE)
    if daemon:
        out["status"] = columns_of(daemon, STATUS)
    out.update(environment_tables(streams[ENVIRONMENT_CHANNEL]))
    if streams[JOINT_STATE_CHANNEL]:
        out["joint_state"] = joint_table(streams[JOINT_STATE_CHANNEL])
    return out
