"""Authenticated messages, the Python side of cpp/include/dvf_rt/daemon/message_auth.hpp
(docs/security.md): the same trailer after each encoded LCM message,

    b"DVFA" | role (1) | epoch (8) | counter (8) | stamp_us (8) | tag (32)

big-endian, the tag HMAC-SHA256 (Python's hmac) under the role's key of the channel name, a
zero byte, the message and the trailer before the tag. One key per role, in ROLE.key files of
64 hex digits readable by their owner only."""

from __future__ import annotations

import hashlib
import hmac
import os
import stat
import struct
import threading
import time
from pathlib import Path

from . import core

ROLES = core.ROLES
REFUSALS = core.AUTH_REFUSALS  # status_t.auth_refused's order
# The trailer's layout from the core: its head (every field before the tag) as one struct.
MAGIC = core.AUTH_TRAILER["magic"]
_FIELDS = core.AUTH_TRAILER["fields"]
_INTEGER = {1: "b", 2: "h", 4: "i", 8: "q"}
_HEAD_FIELDS = [(name, n) for name, n in _FIELDS if name != "tag"]
HEAD_NAMES = tuple(name for name, _ in _HEAD_FIELDS)
HEAD = struct.Struct(
    ">" + "".join(f"{n}s" if name == "magic" else _INTEGER[n] for name, n in _HEAD_FIELDS)
)
if HEAD_NAMES != ("magic", "role", "epoch", "counter", "stamp_us"):  # what sign() packs
    raise ImportError(f"dvf_rt.security: the core's trailer head is {HEAD_NAMES}")
TAG_BYTES = dict(_FIELDS)["tag"]
TRAILER_BYTES = HEAD.size + TAG_BYTES
# the daemon's signed input channels (their default names) and who may publish each
CHANNEL_ROLES = {
    channel: role
    for channel, role in (core.CHANNELS[s] for s in core.DAEMON_STREAMS)
    if role != "daemon"
}


def read_key(path: str | Path) -> bytes:
    """A role key; ValueError saying what is wrong (missing, readable by others, malformed)."""
    p = Path(path)
    try:
        mode = p.stat().st_mode
    except OSError as err:
        raise ValueError(f"{path}: no such key file") from err
    if mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise ValueError(
            f"{path}: readable by group or others; expected mode 0600 (chmod 600 {path})"
        )
    text = p.read_text().strip()
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b""
    if len(key) != 32:
        raise ValueError(f"{path}: expected 64 hex digits (dvf-rt keygen writes one)")
    return key


def keygen(path: str | Path, force: bool = False) -> Path:
    """A new random 32-byte key at `path`, mode 0600 from its creation."""
    p = Path(path)
    flags = os.O_WRONLY | os.O_CREAT | (os.O_TRUNC if force else os.O_EXCL)
    fd = os.open(p, flags, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(os.urandom(32).hex() + "\n")
    os.chmod(p, 0o600)
    return p


def deployment_keys(folder: str | Path) -> Path:
    """Every role's key in `folder` (made 0700): what dvf-rtd's security.keys names."""
    d = Path(folder)
    d.mkdir(mode=0o700, parents=True, exist_ok=True)
    os.chmod(d, 0o700)
    for role in ROLES:
        keygen(d / f"{role}.key")
    return d


def _tag(key: bytes, channel: str, message: bytes, head: bytes) -> bytes:
    return hmac.new(key, channel.encode() + b"\0" + message + head, hashlib.sha256).digest()


class Signer:
    """Signs one sender's messages: a random epoch drawn at its start, a counter from 1."""

    def __init__(self, role: str, key: bytes):
        self.role = ROLES.index(role)
        self.key = key
        self.epoch = int.from_bytes(os.urandom(8), "big", signed=True)
        self.counter = 0

    def sign(self, channel: str, message: bytes, stamp_us: int | None = None) -> bytes:
        self.counter += 1
        stamp = time.time_ns() // 1000 if stamp_us is None else stamp_us
        head = HEAD.pack(MAGIC, self.role, self.epoch, self.counter, stamp)  # HEAD_NAMES' order
        return message + head + _tag(self.key, channel, message, head)


def without_trailer(data: bytes) -> bytes:
    """The message of `data`, its trailer (if it has one) cut off: what a relay re-signs."""
    if len(data) >= TRAILER_BYTES and data[-TRAILER_BYTES:][: len(MAGIC)] == MAGIC:
        return data[:-TRAILER_BYTES]
    return data


class RelaySigner:
    """A signing relay's publisher: each message re-signed with the key of its channel's role
    (CHANNEL_ROLES) from a deployment's folder, a trailer it came with cut off first; with no
    folder, published as it is (an open bus). Everything else is the lcm.LCM's."""

    def __init__(self, lc, keys: str | Path | None):
        self._lc = lc
        self._signers = {}
        if keys is not None:
            for role in set(CHANNEL_ROLES.values()):
                self._signers[role] = Signer(role, read_key(Path(keys) / f"{role}.key"))

    def publish(self, channel: str, data: bytes) -> None:
        signer = self._signers.get(CHANNEL_ROLES.get(channel))
        self._lc.publish(channel, signer.sign(channel, without_trailer(data)) if signer else data)

    def __getattr__(self, name):  # subscribing and handling: the LCM's own
        return getattr(self._lc, name)


class Verifier:
    """Checks messages of one role as the daemon does (a peer checking the daemon's status):
    the tag under that role's key, the stamp within `window` [s] of this host's clock, and
    each sender's counter advancing."""

    def __init__(self, role: str, key: bytes, window: float = 1.0):
        self.role, self.key, self.window_us = ROLES.index(role), key, int(window * 1e6)
        self.counters: dict[int, int] = {}

    def refusal(self, channel: str, data: bytes, now_us: int | None = None) -> str | None:
        """None for an authentic message, else why not (one of REFUSALS)."""
        if len(data) < TRAILER_BYTES or data[-TRAILER_BYTES:][: len(MAGIC)] != MAGIC:
            return "unsigned"
        message, head, tag = (
            data[:-TRAILER_BYTES],
            data[-TRAILER_BYTES:-TAG_BYTES],
            data[-TAG_BYTES:],
        )
        fields = dict(zip(HEAD_NAMES, HEAD.unpack(head)))
        role, epoch, counter = fields["role"], fields["epoch"], fields["counter"]
        stamp = fields["stamp_us"]
        if not hmac.compare_digest(_tag(self.key, channel, message, head), tag):
            return "bad tag"
        if role != self.role:
            return "wrong role"
        if counter <= self.counters.get(epoch, 0):
            return "replayed"
        now = time.time_ns() // 1000 if now_us is None else now_us
        if abs(stamp - now) > self.window_us:
            return "stale"
        self.counters[epoch] = counter
        return None


class SecureLCM:
    """An lcm.LCM whose publish() signs with this process's role key and whose subscribers on
    the `trusted` channels ({channel: (role, key)}) hear only messages that verify (the
    daemon's status), each subscriber through a verifier of its own; the rest is lcm.LCM's.
    publish() may be called from several threads: each message leaves in its counter's order
    (a receiver refuses a counter that went back as replayed)."""

    def __init__(self, lc, signer: Signer | None, trusted: dict | None = None):
        self._lc, self._signer, self._trusted = lc, signer, trusted or {}
        self._publishing = threading.Lock()
        self.refused: dict[str, int] = {}
        self.raw = lc  # unchecked, unsigned: for a logger, which records what the bus carried

    def trust(self, channel: str, role: str, key: bytes) -> None:
        """Subscribers on `channel` from now on hear only what `role`'s `key` signed."""
        self._trusted[channel] = (role, key)

    def publish(self, channel: str, data: bytes) -> None:
        with self._publishing:
            self._lc.publish(channel, self._signer.sign(channel, data) if self._signer else data)

    def subscribe(self, channel: str, handler):
        if channel not in self._trusted:
            return self._lc.subscribe(channel, handler)
        verifier = Verifier(*self._trusted[channel])

        def checked(ch, data):
            why = verifier.refusal(ch, data)
            if why is None:
                handler(ch, data)
            else:
                self.refused[why] = self.refused.get(why, 0) + 1

        return self._lc.subscribe(channel, checked)

    def __getattr__(self, name):
        return getattr(self._lc, name)
