"""Where a field lies in an encoded LCM message, found from the generated type itself (by
encoding two messages that differ in that field only), so that no byte offset is copied from
the .lcm files. Offsets count from the start of the encoding: the 8-byte type hash first."""

from __future__ import annotations

import copy
import functools


def _first_last_difference(a: bytes, b: bytes, what: str) -> tuple[int, int]:
    n = min(len(a), len(b))
    diff = [i for i in range(n) if a[i] != b[i]]
    if not diff:
        raise ValueError(f"{what}: the two encodings do not differ before {n} bytes")
    return diff[0], diff[-1]


def field_span(make, name: str) -> tuple[int, int]:
    """[start, end) of the integer field `name` in the encoding of make() (a new message):
    the bytes that change when it goes from 0 to -1 (all its bytes set, whatever its width)."""
    zero = make()
    ones = copy.deepcopy(zero)
    setattr(zero, name, 0)
    setattr(ones, name, -1)
    a, b = zero.encode(), ones.encode()
    if len(a) != len(b):
        raise ValueError(f"{type(zero).__name__}.{name}: not a fixed-size integer field")
    first, last = _first_last_difference(a, b, f"{type(zero).__name__}.{name}")
    return first, last + 1


@functools.cache
def field_slice(message_type, name: str) -> slice:
    """field_span of a generated type's new message, as a slice, found once per field."""
    return slice(*field_span(message_type, name))


def first_length_at(make, grow) -> int | None:
    """Where the length of the first variable-size field (an array's count or a string's
    length, int32 big-endian as LCM writes them) starts in make()'s encoding; grow(message)
    adds one element or character to that field. None when grow is None (no such field)."""
    if grow is None:
        return None
    short = make()
    long = copy.deepcopy(short)
    grow(long)
    a, b = short.encode(), long.encode()
    name = type(short).__name__
    first, _ = _first_last_difference(a, b, name)
    # n -> n + 1 without a carry changes the int32's last byte only: it ends at `first`
    # (a carry, 0x..FF -> 0x..00 in the byte after, would put it one byte early)
    carry = first + 1 < len(a) and a[first + 1] == 0xFF and b[first + 1] == 0x00
    if first < 3 or b[first] != a[first] + 1 or carry:
        raise ValueError(f"{name}: grow() did not add one to a length of at most 254")
    return first - 3
