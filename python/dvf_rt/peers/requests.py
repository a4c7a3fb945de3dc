"""The console's requests: arm and disarm the daemon (send the request, wait for its status to
confirm or refuse), and its enabling device held (docs/security.md)."""

from __future__ import annotations

import threading
import time
from typing import NamedTuple

from ..channels import COMMAND_CHANNEL, STATUS_CHANNEL
from ..codes import safety_names


class Answer(NamedTuple):
    done: bool  # the daemon's status shows the request carried out
    said: str  # its last word (state and reason), or why there is none
    heard: bool  # a dvf-rtd answered at all (False: none on the status channel)


def request(
    lc,
    command: str,
    command_channel: str = COMMAND_CHANNEL,
    status_channel: str = STATUS_CHANNEL,
    timeout: float = 3.0,
    run_id: int = 0,
    requester: str = "dvf-rt",
) -> Answer:
    """Send ARM or DISARM (again every 0.25 s) until the daemon's status shows it done, or
    `timeout` [s]."""
    from ..lcmtypes import command_t, status_t
    from .clock import wall_utime

    want = {"arm": 1, "disarm": 0}[command]
    answers: list = []
    sub = lc.subscribe(status_channel, lambda _c, data: answers.append(status_t.decode(data)))
    last = None
    try:
        msg = command_t()
        msg.command = command_t.ARM if command == "arm" else command_t.DISARM
        msg.run_id = run_id
        msg.requester = requester
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            msg.utime = wall_utime()
            lc.publish(command_channel, msg.encode())
            msg.seq += 1
            resend = min(deadline, time.monotonic() + 0.25)
            while time.monotonic() < resend:
                lc.handle_timeout(20)
                for st in answers:
                    if st.component != "dvf-rtd" or (run_id and st.run_id != run_id):
                        continue
                    last = f"{safety_names().get(st.safety, st.safety)}: {st.reason}"
                    if st.safety == want:
                        return Answer(True, last, True)
                answers.clear()
        if last is None:
            return Answer(
                False, f"no answer from dvf-rtd on {status_channel} within {timeout:g} s", False
            )
        return Answer(False, f"not {command}ed within {timeout:g} s; dvf-rtd says {last}", True)
    finally:
        lc.unsubscribe(sub)


class EnablingDevice:
    """The simulated console's enabling device (a deadman switch), held from hold() (or entering
    the context) to release(): a thread of its own sends ENABLE every `period` [s], so that a
    daemon configured with safety.enable_timeout arms and stays ARMED; once released the
    daemon HOLDs within its timeout. `lc` must allow publishing from two threads (SecureLCM
    does)."""

    def __init__(
        self,
        lc,
        command_channel: str = COMMAND_CHANNEL,
        run_id: int = 0,
        period: float = 0.05,
        requester: str = "dvf-rt",
    ):
        if not period > 0:
            raise ValueError(f"EnablingDevice: period {period}: expected > 0 s")
        self._lc, self._channel, self._period = lc, command_channel, period
        self._run_id, self._requester = run_id, requester
        self._released = threading.Event()
        self._thread = threading.Thread(target=self._hold, name="enabling device", daemon=True)
        self.sent = 0

    def _hold(self) -> None:
        from ..lcmtypes import command_t
        from .clock import wall_utime

        msg = command_t()
        msg.command = command_t.ENABLE
        msg.run_id = self._run_id
        msg.requester = self._requester
        while not self._released.is_set():
            msg.utime = wall_utime()
            msg.seq = self.sent
            self._lc.publish(self._channel, msg.encode())
            self.sent += 1
            self._released.wait(self._period)

    def hold(self) -> EnablingDevice:
        self._thread.start()
        return self

    def release(self) -> None:
        """Idempotent; nothing to do when it was never held."""
        self._released.set()
        if self._thread.is_alive():
            self._thread.join()

    def __enter__(self) -> EnablingDevice:
        return self.hold()

    def __exit__(self, *exc) -> None:
        self.release()
