"""Arm and disarm the daemon: send the request, wait for its status to confirm or refuse."""

from __future__ import annotations

import time
from typing import NamedTuple

SAFETY_NAMES = {0: "DISARMED", 1: "ARMED", 2: "HOLD", 3: "STOPPED"}


class Answer(NamedTuple):
    done: bool  # the daemon's status shows the request carried out
    said: str  # its last word (state and reason), or why there is none
    heard: bool  # a dvf-rtd answered at all (False: none on the status channel)


def request(
    lc,
    command: str,
    command_channel: str = "DVF_COMMAND",
    status_channel: str = "DVF_STATUS",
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
                    last = f"{SAFETY_NAMES.get(st.safety, st.safety)}: {st.reason}"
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
