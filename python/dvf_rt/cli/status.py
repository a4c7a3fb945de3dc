"""dvf-rt status: every daemon on the bus, from its heartbeat (status_t): live in the terminal
until Ctrl-C, or with --once what was heard within --timeout (--json for scripts). With
--daemon-key-file only status signed with the daemon's key is believed: a forged heartbeat
is counted as not the daemon's, never shown as its.
Exit codes: 0 a daemon heard (live: stopped by Ctrl-C), 2 bad arguments, 3 LCM could not
start, 4 no daemon heard (--once)."""

from __future__ import annotations

import argparse
import json
import struct
import sys
import time

from ..channels import STATUS_CHANNEL
from ..codes import safety_names
from .arm import NO_DAEMON
from .common import add_key_options, add_lcm_option, handled, open_lcm, stop_on_signals

REFRESH = 0.5  # [s] between redraws of the live view


def add_parser(sub) -> None:
    p = sub.add_parser("status", help="every daemon on the bus, live (--once: exit 4 if none)")
    p.add_argument("--once", action="store_true", help="listen --timeout, print, exit")
    p.add_argument("--json", action="store_true", help="with --once: one JSON document")
    p.add_argument("--timeout", type=float, default=1.0, help="with --once: listen for [s]")
    p.add_argument("--status-channel", default=STATUS_CHANNEL)
    add_key_options(p, None)
    add_lcm_option(p)
    p.set_defaults(func=run)


def decode_status(data: bytes):
    """status_t from the bus, None for bytes that are not one (a trailer after the message is
    ignored by the decoder: docs/security.md)."""
    from ..lcmtypes import status_t

    try:
        return status_t.decode(data)
    except (ValueError, struct.error, IndexError, OverflowError, MemoryError):
        return None


class Heard:
    """The newest status of each daemon run on the bus, with its control and status rates
    (from its first status heard to its newest: cycles and seq over the time between)."""

    def __init__(self):
        self.first: dict[int, object] = {}
        self.newest: dict[int, object] = {}

    def take(self, data: bytes) -> None:
        """A status_t as it came off the bus; bytes that do not decode into one are ignored."""
        s = decode_status(data)
        if s is not None:
            self.add(s)

    def add(self, s) -> None:
        if s.component != "dvf-rtd" or s.run_id == 0:
            return
        self.first.setdefault(s.run_id, s)
        if s.run_id not in self.newest or s.seq > self.newest[s.run_id].seq:
            self.newest[s.run_id] = s

    def rates(self, run_id: int) -> tuple[float, float] | None:
        """[Hz] control cycles and status messages per second, None before two statuses."""
        a, b = self.first[run_id], self.newest[run_id]
        span = 1e-6 * (b.utime - a.utime)
        if span <= 0:
            return None
        return (b.cycles - a.cycles) / span, (b.seq - a.seq) / span

    def record(self, run_id: int) -> dict:
        """The run's newest status as plain values, SI units in the names."""
        s = self.newest[run_id]
        safety = safety_names().get(s.safety, str(s.safety))
        rates = self.rates(run_id)
        return {
            "run_id": s.run_id,
            "safety": safety,
            "reason": s.reason,
            "authenticated": bool(s.authenticated),
            "utime_us": s.utime,
            "cycles": s.cycles,
            "overruns": s.overruns,
            "hold_episodes": s.hold_episodes,
            "control_rate_hz": None if rates is None else rates[0],
            "status_rate_hz": None if rates is None else rates[1],
            "window_s": s.window,
            "wake_p50_s": s.wake_p50,
            "wake_p99_s": s.wake_p99,
            "compute_p50_s": s.compute_p50,
            "compute_p99_s": s.compute_p99,
            "config_result": s.config_result,
            "message": s.message,
            "channels": {
                ch: {
                    "received": s.received[i],
                    "dropped": s.dropped[i],
                    "not_authentic": int(sum(s.auth_refused[i])) if s.num_auth_reasons else 0,
                    "rejected": s.rejected[i],
                }
                for i, ch in enumerate(s.channel)
            },
        }


def describe(r: dict) -> list[str]:
    """A record() as the lines the terminal shows."""
    bus = "authenticated" if r["authenticated"] else "OPEN bus (no keys: anyone can drive it)"
    rate = (
        "rates: measuring"
        if r["control_rate_hz"] is None
        else f"{r['control_rate_hz']:.1f} control cycles/s, {r['status_rate_hz']:.1f} status/s"
    )
    lines = [
        f"dvf-rtd run {r['run_id']}: {r['safety']} ({r['reason'] or 'no transition yet'}); {bus}",
        f"  {r['cycles']} cycles, {r['overruns']} overruns, {r['hold_episodes']} HOLD episodes; "
        + rate,
        f"  wake-up p50 {r['wake_p50_s'] * 1e6:.1f} / p99 {r['wake_p99_s'] * 1e6:.1f} us, "
        f"compute p50 {r['compute_p50_s'] * 1e6:.1f} / p99 {r['compute_p99_s'] * 1e6:.1f} us "
        f"(over {r['window_s'] * 1e3:.0f} ms)",
    ]
    if r["config_result"]:
        lines.append(f"  configuration: {r['config_result']}")
    if r["message"]:
        lines.append(f"  {r['message']}")
    for ch, c in r["channels"].items():
        lines.append(
            f"  {ch:22s} {c['received']:>10d} received {c['dropped']:>8d} dropped "
            f"({c['not_authentic']} not authentic) {c['rejected']:>8d} rejected"
        )
    return lines


def refusals(lc) -> str:
    refused = getattr(lc, "refused", {})
    if not refused:
        return ""
    return "not the daemon's (ignored): " + ", ".join(
        f"{n} {reason}" for reason, n in sorted(refused.items())
    )


def run(args: argparse.Namespace) -> int:
    from ..lcm_io import subscribe

    if args.once and not 0 < args.timeout < float("inf"):
        print(f"dvf-rt status: --timeout {args.timeout}: expected > 0 s", file=sys.stderr)
        return 2
    if args.json and not args.once:
        print("dvf-rt status: --json needs --once", file=sys.stderr)
        return 2
    lc = open_lcm(args.lcm_url, "dvf-rt status", args, None, args.status_channel)
    heard = Heard()
    subscribe(lc, args.status_channel, lambda _ch, data: heard.take(data))
    if args.once:
        end = time.monotonic() + args.timeout
        while (left := end - time.monotonic()) > 0:
            lc.handle_timeout(max(1, int(left * 1e3)))
        records = [heard.record(i) for i in sorted(heard.newest)]
        if args.json:
            print(json.dumps({"daemons": records, "ignored": getattr(lc, "refused", {})}))
        else:
            if refusals(lc):
                print(f"dvf-rt status: {refusals(lc)}", flush=True)
            for r in records:
                print("\n".join(describe(r)), flush=True)
        if not records:
            print(
                f"dvf-rt status: no daemon heard on {args.status_channel} within "
                f"{args.timeout:g} s",
                file=sys.stderr,
            )
            return NO_DAEMON
        return 0
    stopped = stop_on_signals()
    tty = sys.stdout.isatty()
    next_draw = time.monotonic()
    while not stopped() and handled(lc, 50, stopped):
        if time.monotonic() < next_draw:
            continue
        next_draw += REFRESH
        lines = [f"dvf-rt status on {args.status_channel} (Ctrl-C ends)"]
        if refusals(lc):
            lines.append(refusals(lc))
        for i in sorted(heard.newest):
            lines += describe(heard.record(i))
        if not heard.newest:
            lines.append("no daemon heard yet")
        # a terminal is redrawn in place; a pipe gets one block per refresh
        print(("\x1b[H\x1b[J" if tty else "") + "\n".join(lines), flush=True)
    return 0
