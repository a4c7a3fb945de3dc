"""Options and behaviour the LCM commands share."""

from __future__ import annotations

import signal
import sys

from ..lcm_io import DEFAULT_URL


def add_lcm_option(parser) -> None:
    parser.add_argument("--lcm-url", default=DEFAULT_URL, help=f"LCM provider URL ({DEFAULT_URL})")


def add_peer_options(parser, channel: str, who: str) -> None:
    """The options every publishing peer shares: its channel, the daemon's heartbeat channel and
    --pause (a stalled `who`)."""
    parser.add_argument("--channel", default=channel)
    parser.add_argument("--status-channel", default="DVF_STATUS", help="the daemon's heartbeat")
    parser.add_argument(
        "--pause",
        type=float,
        nargs=2,
        action="append",
        default=[],
        metavar=("AT", "FOR"),
        help=f"stop publishing at AT [s] for FOR [s] (a stalled {who}; repeatable)",
    )
    add_lcm_option(parser)


def start_peer(url: str, status_channel: str, who: str):
    """LCM on `url` (exit 3 when it cannot start) and the peer's stop(): true after SIGINT or
    SIGTERM, and each call hears the daemon's heartbeat (peers/heartbeat.py says a silence)."""
    from ..peers.heartbeat import DaemonWatch

    lc = open_lcm(url, who)
    stopped = stop_on_signals()
    watch = DaemonWatch(lc, status_channel, who)

    def stop() -> bool:
        watch.poll()
        return stopped()

    return lc, stop


def open_lcm(url: str, who: str):
    """lcm.LCM on `url`, or exit 3 with the fix (no multicast route is the usual cause)."""
    import lcm

    try:
        return lcm.LCM(url)
    except (RuntimeError, OSError) as err:
        print(
            f"{who}: LCM could not start on {url}: {err}; for udpm a multicast route is "
            "needed, e.g. 'ip route add 224.0.0.0/4 dev lo'",
            file=sys.stderr,
        )
        sys.exit(3)


def stop_on_signals():
    """A callable that turns true after SIGINT or SIGTERM."""
    stopped = []

    def handler(_sig, _frame):
        stopped.append(True)

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    return lambda: bool(stopped)


def ready(who: str) -> None:
    """The line `dvf-rt up` waits for."""
    print(f"{who}: ready", flush=True)
