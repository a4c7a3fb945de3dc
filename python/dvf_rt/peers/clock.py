"""Periodic loops for the peers, and the clock their messages are stamped with."""

from __future__ import annotations

import time


def wall_utime() -> int:
    """Wall-clock time in microseconds: the clock every peer stamps `utime` with (the daemon
    maps each sender's stamps onto its own run clock by the smallest delay it sees)."""
    return time.time_ns() // 1000


class Periodic:
    """Absolute schedule at `rate` Hz on the monotonic clock; late wake-ups are counted and the
    schedule is kept (no drift), missed periods are skipped."""

    def __init__(self, rate: float):
        if not rate > 0:
            raise ValueError(f"Periodic: rate = {rate}: expected a rate > 0 [Hz]")
        self.period = 1.0 / rate
        self.start = time.monotonic()
        self.k = 0
        self.skipped = 0

    def elapsed(self) -> float:
        """Seconds since the start on the schedule: k / rate."""
        return self.k * self.period

    def wait(self) -> None:
        self.k += 1
        due = self.start + self.k * self.period
        left = due - time.monotonic()
        if left > 0:
            time.sleep(left)
        elif -left > self.period:
            missed = int(-left / self.period)
            self.skipped += missed
            self.k += missed
