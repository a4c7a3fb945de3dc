"""Fault injection over LCM, for the reliability suite (tests/test_reliability.py) and for
anyone shaking their own set-up. Seeded: the same arguments send the same bytes. With KEYS (a
deployment's key folder, the last argument) every message but junk's is signed with its
channel's role key, as an insider holding the keys would (a relay's re-signed: the trailer it
came with cut off): the faults then reach the daemon's validators behind its authentication.

    python -m dvf_rt.peers.faults junk URL COUNT SEED
        COUNT messages on every channel the daemon subscribes to: random bytes of random
        length, valid messages cut short, valid messages with bytes flipped, oversized ones
        (4 KiB of noise after a valid message) and valid ones with a huge or negative array
        length (the type hash intact), in turn; then prints one JSON line of what it sent.
    python -m dvf_rt.peers.faults nonfinite URL COUNT SEED
        Listens to the joint and environment streams and answers COUNT of their messages with
        a copy one seq newer in which one numeric field is NaN, +inf or -inf (positions,
        velocities, parameters and their rates), so each corrupted copy is the newest the
        daemon has when it next drains its queue; sends as many controller configurations
        with a non-finite gain; then prints one JSON line.
    python -m dvf_rt.peers.faults jump URL SECONDS SEED
        The environment peer's part with a jump: a sphere of radius 15 mm at the origin whose
        centre jumps to (13.3, 0, -6) mm after 2 s: for a tool on its top the reference moves
        10 mm and its normal turns 32 degrees between two messages; 500 states a second.
    python -m dvf_rt.peers.faults disorder URL SECONDS SEED
        A relay from DVF_JOINT_RAW and DVF_ENVIRONMENT_RAW (the device and environment peers
        started with --channel on those) to the daemon's channels for SECONDS: joint seqs
        doubled; from 2 s each sample sent twice, from 2.5 s pairs swapped, from 3 s each
        followed by a copy one seq newer stamped 20 ms earlier, at 3.8 s nothing for 0.15 s
        (SEED unused: the schedule is fixed); prints what it did as one JSON line.
    python -m dvf_rt.peers.faults flood URL SECONDS SEED
        The same relay, as it is for 3 s, then at 10 times the rate (every message sent 10
        times, seq renumbered and stamped 1 us apart so each copy is newer, the last the real
        one) plus one junk message per channel with each joint sample.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np

from ..channels import COMMAND_CHANNEL, CONFIG_CHANNEL, ENVIRONMENT_CHANNEL, JOINT_STATE_CHANNEL
from ..lcm_io import subscribe
from ..lcmtypes import environment_t, joint_state_t
from ..wire import field_slice, first_length_at

CHANNELS = (JOINT_STATE_CHANNEL, ENVIRONMENT_CHANNEL, CONFIG_CHANNEL, COMMAND_CHANNEL)


def _templates() -> dict:
    """Per channel, a maker of one valid message (the template the junk is cut from) and how
    to add one element to its first variable-size field (None: it has none)."""
    from ..lcmtypes import command_t, controller_config_t
    from .device import joint_message
    from .environment import environment_message

    def joint():
        return joint_message(np.zeros(6), 1, int(time.time() * 1e6))

    def grow_joint(m):
        m.num_joints += 1
        m.position.append(0.0)
        m.velocity.append(0.0)

    def env():
        sphere = dict(
            kind="sphere", t_env=0.0, params=[0, 0, 0, 0.015], dparams=[0] * 4, ddparams=[0] * 4
        )
        return environment_message(sphere, 1, int(time.time() * 1e6))

    def grow_env(m):
        m.num_params += 1
        for field in (m.params, m.dparams, m.ddparams):
            field.append(0.0)

    def config():
        c = controller_config_t()
        c.k_p, c.k_r, c.feedforward, c.law = 10.0, 1.0, 2, 3
        return c

    def command():
        c = command_t()
        c.command = 99  # no such command
        return c

    def grow_command(m):
        m.requester += "x"

    makers = (joint, env, config, command)
    grows = (grow_joint, grow_env, None, grow_command)
    return dict(zip(CHANNELS, zip(makers, grows)))


def junk(lc, count: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    made = _templates()
    templates = {c: make().encode() for c, (make, _) in made.items()}
    # where each message's first length is (None: it has no array or string)
    length_at = {c: first_length_at(make, grow) for c, (make, grow) in made.items()}
    sent = {c: 0 for c in CHANNELS}
    for k in range(count):
        for channel, valid in templates.items():
            at = length_at[channel]
            kind = k % 5
            if kind == 0:  # random bytes, random length
                data = rng.bytes(int(rng.integers(0, 300)))
            elif kind == 1:  # cut short
                data = valid[: int(rng.integers(0, len(valid)))]
            elif kind == 2 or at is None:  # bytes flipped (the hash among them, now and then)
                raw = bytearray(valid)
                for i in rng.integers(0, len(raw), size=3):
                    raw[i] ^= int(rng.integers(1, 256))
                data = bytes(raw)
            elif kind == 3:  # oversized: a valid message, then 4 KiB of noise
                data = valid + rng.bytes(4096)
            else:  # a huge or negative length with the hash intact
                raw = bytearray(valid)
                raw[at : at + 4] = int(rng.choice([0x40000000, 0x7FFFFFFF, -1, -(2**31)])).to_bytes(
                    4, "big", signed=True
                )
                data = bytes(raw)
            lc.publish(channel, data)
            sent[channel] += 1
        if k % 200 == 199:
            time.sleep(0.002)  # let the receiver breathe: loss is not what is tested
    return {"sent": sent}


def nonfinite(lc, count: int, seed: int, timeout: float = 120.0) -> dict:
    from ..lcmtypes import controller_config_t, environment_t, joint_state_t

    rng = np.random.default_rng(seed)
    bad = (float("nan"), float("inf"), float("-inf"))
    sent = {JOINT_STATE_CHANNEL: 0, ENVIRONMENT_CHANNEL: 0, CONFIG_CHANNEL: 0}
    done = [0]

    def corrupt(fields, m):
        name = fields[int(rng.integers(0, len(fields)))]
        values = list(getattr(m, name))
        values[int(rng.integers(0, len(values)))] = bad[int(rng.integers(0, 3))]
        setattr(m, name, values)

    def live(values) -> bool:  # not one of our own copies coming back
        return all(np.isfinite(values))

    def on_joint(channel, data):
        if done[0] >= count:
            return
        m = joint_state_t.decode(data)
        if not live([*m.position, *m.velocity]):
            return
        m.seq += 1
        corrupt(("position", "velocity"), m)
        lc.publish(channel, m.encode())
        sent[channel] += 1
        done[0] += 1

    def on_env(channel, data):
        if done[0] >= count:
            return
        m = environment_t.decode(data)
        if not live([*m.params, *m.dparams, *m.ddparams]):
            return
        m.seq += 1
        corrupt(("params", "dparams", "ddparams"), m)
        lc.publish(channel, m.encode())
        sent[channel] += 1
        done[0] += 1

    subs = [
        subscribe(lc, JOINT_STATE_CHANNEL, on_joint),
        subscribe(lc, ENVIRONMENT_CHANNEL, on_env),
    ]
    end = time.monotonic() + timeout
    k = 0
    while done[0] < count and time.monotonic() < end:
        lc.handle_timeout(50)
        if k < count // 10:  # and some configurations with a non-finite gain
            c = controller_config_t()
            c.seq = 10**9 + k
            c.k_p, c.k_r, c.feedforward, c.law = bad[k % 3], 1.0, 2, 3
            lc.publish(CONFIG_CHANNEL, c.encode())
            sent[CONFIG_CHANNEL] += 1
            k += 1
    for s in subs:
        lc.unsubscribe(s)
    return {"sent": sent, "complete": done[0] >= count}


def _stamp_spans() -> tuple[slice, slice]:
    """Where utime and seq lie in a joint_state_t, the same in an environment_t."""
    spans = [
        tuple(field_slice(t, f) for f in ("utime", "seq")) for t in (joint_state_t, environment_t)
    ]
    if spans[0] != spans[1]:
        raise ValueError(f"joint_state_t and environment_t stamp in different places: {spans}")
    return spans[0]


UTIME_AT, SEQ_AT = _stamp_spans()  # once: restamp runs on the flood's every message


def restamp(data: bytes, seq: int, utime_shift_us: int = 0) -> bytes:
    """A joint_state_t or environment_t with a new seq and its utime moved by
    `utime_shift_us` (both big-endian integers, at UTIME_AT and SEQ_AT)."""
    u, s = UTIME_AT, SEQ_AT
    utime = int.from_bytes(data[u], "big", signed=True) + utime_shift_us
    return (
        data[: u.start]
        + utime.to_bytes(u.stop - u.start, "big", signed=True)
        + data[u.stop : s.start]
        + seq.to_bytes(s.stop - s.start, "big", signed=True)
        + data[s.stop :]
    )


def stamp_seq(data: bytes) -> int:
    """The seq of a joint_state_t or environment_t."""
    return int.from_bytes(data[SEQ_AT], "big", signed=True)


RAW = {"DVF_JOINT_RAW": JOINT_STATE_CHANNEL, "DVF_ENVIRONMENT_RAW": ENVIRONMENT_CHANNEL}
# disorder's schedule [s] after it starts: clean, then each fault for half a second, a gap.
DISORDER = {"duplicate": (2.0, 2.5), "reorder": (2.5, 3.0), "backwards": (3.0, 3.5)}
GAP = (3.8, 0.15)  # start, length [s]: longer than safety.joint_stale


def _relay(lc, seconds: float, forward) -> None:
    start = time.monotonic()
    for raw in RAW:
        subscribe(lc, raw, lambda ch, data: forward(ch, data, time.monotonic() - start))
    while time.monotonic() - start < seconds:
        lc.handle_timeout(5)


def disorder(lc, seconds: float, seed: int) -> dict:
    """Relays the device's joints (seq doubled, so there is room between them) and the
    environment as they are, except: each joint sample sent twice, then pairs swapped, then
    after each sample a copy one seq newer stamped 20 ms earlier, then a gap."""
    sent = {"duplicated": 0, "swapped": 0, "backwards": 0, "withheld": 0, "forwarded": 0}
    held = []

    def forward(channel, data, t):
        out = RAW[channel]
        if out != JOINT_STATE_CHANNEL:
            lc.publish(out, data)
            return
        seq = 2 * stamp_seq(data)
        msg = restamp(data, seq)
        if GAP[0] <= t < GAP[0] + GAP[1]:
            sent["withheld"] += 1
            return
        phase = next((name for name, (a, b) in DISORDER.items() if a <= t < b), None)
        if phase == "reorder" and not held:
            held.append(msg)  # sent after the next one
            return
        lc.publish(out, msg)
        sent["forwarded"] += 1
        if held:
            lc.publish(out, held.pop())
            sent["swapped"] += 1
        if phase == "duplicate":
            lc.publish(out, msg)
            sent["duplicated"] += 1
        elif phase == "backwards":
            lc.publish(out, restamp(msg, seq + 1, -20000))
            sent["backwards"] += 1

    _relay(lc, seconds, forward)
    return {"sent": sent, "gap_s": GAP}


def flood(lc, seconds: float, seed: int, factor: int = 10, idle: float = 3.0) -> dict:
    """Relays the device's joints and the environment as they are for `idle` seconds, then at
    `factor` times their rate (each message sent `factor` times, seq renumbered and stamped
    1 us apart so that every copy is new, the last of each burst the real one) with one junk
    message per channel with every joint sample."""
    rng = np.random.default_rng(seed)
    sent = {c: 0 for c in CHANNELS}

    def forward(channel, data, t):
        out = RAW[channel]
        seq = stamp_seq(data)
        n = factor if t >= idle else 1
        # seq * factor + factor - 1 and the real stamp: the real one, in both phases; each copy
        # before it 1 us earlier, so that each is newer than the one before by seq and time
        for i in range(n):
            lc.publish(out, restamp(data, factor * seq + factor - n + i, i - n + 1))
        sent[out] += n
        if out == JOINT_STATE_CHANNEL and n > 1:
            for junk_channel in CHANNELS:
                lc.publish(junk_channel, rng.bytes(int(rng.integers(1, 200))))
                sent[junk_channel] += 1

    _relay(lc, seconds, forward)
    return {"sent": sent, "factor": factor, "idle_s": idle}


class JumpProfile:
    """A still sphere whose centre jumps by `offset` [m] at `at` [s]."""

    def __init__(self, r0=0.015, offset=(0.0133, 0.0, -0.006), at=2.0):
        self.r0, self.offset, self.at = r0, np.asarray(offset, float), at

    def state(self, t: float) -> dict:
        c = self.offset if t >= self.at else np.zeros(3)
        zero = np.zeros(4)
        return {
            "kind": "sphere",
            "t_env": t,
            "params": np.r_[c, self.r0],
            "dparams": zero,
            "ddparams": zero,
        }


KINDS = ("junk", "nonfinite", "jump", "disorder", "flood")
USAGE = f"usage: python -m dvf_rt.peers.faults {'|'.join(KINDS)} URL COUNT|SECONDS SEED [KEYS]"


def main(argv: list[str]) -> int:
    import lcm

    try:
        what, url, count, seed = argv[0], argv[1], int(argv[2]), int(argv[3])
        if len(argv) > 5:
            raise ValueError
    except (IndexError, ValueError):
        print(
            f"faults: {' '.join(argv)!r}: expected 4 arguments, the last two integers, and "
            f"optionally KEYS\n{USAGE}",
            file=sys.stderr,
        )
        return 2
    if what not in KINDS or count < 0:
        print(
            f"faults: {what!r} {count}: expected one of {', '.join(KINDS)} and a count >= 0"
            f"\n{USAGE}",
            file=sys.stderr,
        )
        return 2
    try:
        lc = lcm.LCM(url)
    except RuntimeError as err:
        print(f"faults: {url}: LCM could not start ({err})", file=sys.stderr)
        return 2
    if what != "junk":  # junk stays unsigned: junk
        from ..security import RelaySigner

        try:
            lc = RelaySigner(lc, argv[4] if len(argv) == 5 else None)
        except ValueError as err:
            print(f"faults: KEYS: {err}", file=sys.stderr)
            return 2
    if what == "junk":
        result = junk(lc, count, seed)
    elif what == "nonfinite":
        result = nonfinite(lc, count, seed)
    elif what == "jump":
        from .environment import run_generator

        sent = run_generator(lc, ENVIRONMENT_CHANNEL, JumpProfile(), 500.0, count, lambda: False)
        result = {"sent": {ENVIRONMENT_CHANNEL: sent}}
    elif what == "disorder":
        result = disorder(lc, count, seed)
    elif what == "flood":
        result = flood(lc, count, seed)
    print(json.dumps(result), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
