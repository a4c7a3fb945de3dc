"""A strict reader of the LCM log format, for verification: lcm.EventLog stops at the first
damage without a word, this one says where the damage starts.

Each event: sync word 0xEDA1DA01, event number (int64), timestamp [us] (int64), channel length
(int32), data length (int32), channel, data; all big-endian."""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

SYNC = 0xEDA1DA01
HEADER = struct.Struct(">IqqII")
MAX_CHANNEL = 256
MAX_DATA = 64 << 20


@dataclass
class Event:
    offset: int  # [byte] where the event starts
    number: int
    utime: int  # [us] the logger's time stamp
    channel: str
    data: bytes


@dataclass
class Scan:
    events: list = field(default_factory=list)
    damage: str | None = None  # what is wrong, None when intact
    damage_offset: int | None = None  # [byte] where it starts
    damage_event: int | None = None  # the event number expected there
    size: int = 0


def scan(path: Path) -> Scan:
    """Every intact event of a log up to the first damage, and where that damage starts."""
    raw = Path(path).read_bytes()
    out = Scan(size=len(raw))
    pos, expected = 0, None

    def damaged(what: str, pos: int, number: int) -> Scan:
        out.damage, out.damage_offset, out.damage_event = what, pos, number
        return out

    while pos < len(raw):
        number = expected if expected is not None else 0
        if len(raw) - pos < HEADER.size:
            return damaged(f"truncated: {len(raw) - pos} bytes of an event header", pos, number)
        sync, number_read, utime, clen, dlen = HEADER.unpack_from(raw, pos)
        if sync != SYNC:
            return damaged(f"bad sync word 0x{sync:08X} (expected 0x{SYNC:08X})", pos, number)
        if expected is not None and number_read != expected:
            return damaged(f"event number {number_read}, expected {expected}", pos, number)
        number = number_read
        if clen == 0 or clen > MAX_CHANNEL or dlen > MAX_DATA:
            return damaged(f"implausible lengths (channel {clen}, data {dlen} bytes)", pos, number)
        end = pos + HEADER.size + clen + dlen
        if end > len(raw):
            return damaged(
                f"truncated: the event needs {end - pos} bytes, {len(raw) - pos} left", pos, number
            )
        body = pos + HEADER.size
        try:
            channel = raw[body : body + clen].decode("ascii")
        except UnicodeDecodeError:
            return damaged("the channel name is not text", pos, number)
        out.events.append(Event(pos, number, utime, channel, raw[body + clen : end]))
        pos, expected = end, number + 1
    return out
