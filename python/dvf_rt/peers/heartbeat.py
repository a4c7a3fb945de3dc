"""The daemon's heartbeat as the peers hear it: its status_t, sent at timing.status_rate.

A peer that has heard dvf-rtd says so once when the daemon falls silent for two of its status
periods (the median of the last 20 gaps, which neither a status sent on a state change nor a
host stall moves; at least `floor` seconds), and once when a daemon is heard again (by run id:
a new one is a restart, and comes up DISARMED). A second daemon heard beside the one followed
is left to the daemons, which refuse to share a bus. The peer itself keeps publishing: with no
daemon its messages drive nothing, and a restarted daemon needs them at once."""

from __future__ import annotations

import statistics
import struct
import time
from collections import deque


class DaemonWatch:
    def __init__(self, lc, channel: str, who: str, floor: float = 0.1, say=None):
        self.lc, self.who, self.floor = lc, who, floor
        self.say = say or (lambda line: print(line, flush=True))
        self.heard = None  # monotonic time of the last status from dvf-rtd
        self.gaps: deque[float] = deque(maxlen=20)  # [s] between the last statuses of this run
        self.run_id = None
        self.silent = False
        lc.subscribe(channel, self._on_status)

    def _on_status(self, _channel, data) -> None:
        from ..lcmtypes import status_t

        try:
            s = status_t.decode(data)
        except (ValueError, IndexError, UnicodeDecodeError, struct.error):
            return  # not ours to judge: the daemon counts bad messages
        if s.component != "dvf-rtd":
            return
        if self.run_id is not None and s.run_id != self.run_id and not self.silent:
            return  # a second daemon beside the one followed: the daemons refuse each other
        now = time.monotonic()
        if self.heard is not None and s.run_id == self.run_id and not self.silent:
            self.gaps.append(now - self.heard)
        if self.silent:
            fresh = s.run_id != self.run_id
            self.say(
                f"{self.who}: dvf-rtd heard again"
                + (f", a new run {s.run_id} (it starts DISARMED)" if fresh else "")
            )
            if fresh:
                self.gaps.clear()
        self.heard, self.run_id, self.silent = now, s.run_id, False

    def limit(self) -> float:
        """[s] the silence that counts as the daemon gone."""
        return max(self.floor, 2.0 * statistics.median(self.gaps)) if self.gaps else self.floor

    def poll(self) -> None:
        """Take what has arrived (without waiting) and say a new silence."""
        try:
            while self.lc.handle_timeout(0) > 0:
                pass
        except OSError:  # interrupted by a signal: the next poll takes what has arrived
            return
        if self.heard is None or self.silent:
            return
        quiet = time.monotonic() - self.heard
        if quiet > self.limit():
            self.silent = True
            self.say(
                f"{self.who}: dvf-rtd silent for {quiet * 1e3:.0f} ms (run {self.run_id}): "
                "nothing is driven; still publishing"
            )
