"""Options and behaviour the LCM commands share."""

from __future__ import annotations

import math
import os
import signal
import sys
from pathlib import Path

from ..channels import STATUS_CHANNEL
from ..lcm_io import DEFAULT_URL


def add_lcm_option(parser) -> None:
    parser.add_argument("--lcm-url", default=DEFAULT_URL, help=f"LCM provider URL ({DEFAULT_URL})")


def add_key_options(parser, role: str | None) -> None:
    """--key-file (this command's `role` key: it signs what it publishes) and --daemon-key-file
    (it believes only the daemon's signed status); docs/security.md."""
    if role is not None:
        parser.add_argument(
            "--key-file",
            default=None,
            help=f"the {role} key: sign what is published (dvf-rtd with security.keys takes "
            "nothing unsigned)",
        )
    parser.add_argument(
        "--daemon-key-file",
        default=None,
        help="the daemon's key: believe only status signed with it",
    )


def add_peer_options(parser, channel: str, who: str, role: str | None = None) -> None:
    """The options every publishing peer shares: its channel, the daemon's heartbeat channel,
    --pause (a stalled `who`) and its keys (`role`)."""
    add_key_options(parser, role)
    parser.add_argument("--channel", default=channel)
    parser.add_argument("--status-channel", default=STATUS_CHANNEL, help="the daemon's heartbeat")
    add_span_option(parser, "--pause", f"stop publishing at AT [s] for FOR [s] (a stalled {who})")
    add_lcm_option(parser)


def add_span_option(parser, flag: str, what: str) -> None:
    """A repeatable fault option of [AT, FOR] pairs [s] (a list of pairs in up's tables)."""
    parser.add_argument(
        flag,
        type=float,
        nargs=2,
        action="append",
        default=[],
        metavar=("AT", "FOR"),
        help=f"{what}; repeatable",
    )


def start_peer(url: str, status_channel: str, who: str, args=None, role: str | None = None):
    """LCM on `url` (exit 3 when it cannot start; signing and trusting by `args`' key options)
    and the peer's stop(): true after SIGINT or SIGTERM, and each call hears the daemon's
    heartbeat (peers/heartbeat.py says a silence)."""
    from ..peers.heartbeat import DaemonWatch

    lc = open_lcm(url, who, args, role, status_channel)
    stopped = stop_on_signals()
    watch = DaemonWatch(lc, status_channel, who)

    def stop() -> bool:
        watch.poll()
        return stopped()

    return lc, stop


def open_lcm(
    url: str,
    who: str,
    args=None,
    role: str | None = None,
    status_channel: str = STATUS_CHANNEL,
    daemon_outputs: tuple[str, ...] = (),
):
    """lcm.LCM on `url`, or exit 3 with the fix (no multicast route is the usual cause). With
    `args`' --key-file it signs as `role`; with --daemon-key-file its subscribers on
    `status_channel` (and on the daemon's other `daemon_outputs`) hear only what the daemon
    signed (a bad key file: exit 2)."""
    import lcm

    from ..security import SecureLCM, Signer, read_key

    key_file = getattr(args, "key_file", None)
    daemon_key_file = getattr(args, "daemon_key_file", None)
    try:
        signer = Signer(role, read_key(key_file)) if key_file else None
        daemon = ("daemon", read_key(daemon_key_file)) if daemon_key_file else None
        trusted = {c: daemon for c in (status_channel, *daemon_outputs)} if daemon else {}
    except ValueError as err:
        print(f"{who}: {err}", file=sys.stderr)
        sys.exit(2)
    try:
        lc = lcm.LCM(url)
    except (RuntimeError, OSError) as err:
        print(
            f"{who}: LCM could not start on {url}: {err}; for udpm a multicast route is "
            "needed, e.g. 'ip route add 224.0.0.0/4 dev lo'",
            file=sys.stderr,
        )
        sys.exit(3)
    return SecureLCM(lc, signer, trusted) if signer or trusted else lc


def stop_on_signals():
    """A callable that turns true after SIGINT or SIGTERM."""
    stopped = []

    def handler(_sig, _frame):
        stopped.append(True)

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    return lambda: bool(stopped)


def handled(lc, timeout_ms: int, stopped) -> bool:
    """lc.handle_timeout(timeout_ms); False when the wait was interrupted by the signal that
    ends the command (`stopped`, from stop_on_signals), which LCM reports as an OSError."""
    try:
        lc.handle_timeout(timeout_ms)
    except OSError:
        if stopped():
            return False
        raise
    return True


def ready(who: str) -> None:
    """The line `dvf-rt up` waits for."""
    print(f"{who}: ready", flush=True)


def in_user_terms(message: str, spelled: dict[str, str]) -> str:
    """A core refusal ("Where: field rest", e.g. "ControllerConfig: k_p must be > 0") said
    with the field as the user wrote it (`spelled`: field -> "--k-p -3" or "peers.env.w =
    nan"): "--k-p -3: must be > 0" ("--k-p 900: k_p T must be < 2" where the field is part
    of an expression). Messages about fields the user did not set are kept."""
    import re

    m = re.match(r"^[^:]*: (\w+)(:? )(.*)$", message, re.DOTALL)
    if not m or m.group(1) not in spelled:
        return message
    field, rest = m.group(1), m.group(3)
    # the field goes where it is the subject ("k_p must ..."), and stays in an expression
    said = rest if re.match(r"(must|is|'|and)\b", rest) or m.group(2) == ": " else f"{field} {rest}"
    return f"{spelled[field]}: {said}"


def as_typed(args) -> dict[str, str]:
    """Each option of a parsed command line as it is typed: dest -> "--k-p 20"."""

    def shown(value) -> str:
        if isinstance(value, (list, tuple)):
            return " ".join(shown(v) for v in value)
        return f"{value:g}" if isinstance(value, float) else str(value)

    return {k: f"--{k.replace('_', '-')} {shown(v)}" for k, v in vars(args).items()}


def check_peer_timing(args) -> None:
    """A publishing peer's --rate, --duration and --pause: ValueError ("peer: field ...",
    for in_user_terms) unless they make a schedule."""
    if not (math.isfinite(args.rate) and args.rate > 0.0):
        raise ValueError("peer: rate must be finite and > 0 [Hz]")
    if not (math.isfinite(args.duration) and args.duration >= 0.0):
        raise ValueError("peer: duration must be finite and >= 0 [s] (0: until a signal)")
    if not all(math.isfinite(x) and x >= 0.0 for pair in args.pause for x in pair):
        raise ValueError("peer: pause must be pairs AT FOR of finite times >= 0 [s]")


def output_problem(path: str, flag: str, folder: bool = False) -> str | None:
    """What stands in the way of writing `path` (a file, or with `folder` a directory that is
    made), said as the user's flag, before any work is done; None when nothing does."""
    p = Path(path)
    if folder and p.exists() and not p.is_dir():
        return f"{flag} {path}: a file is there; expected a directory"
    if not folder and p.is_dir():
        return f"{flag} {path}: a directory is there; expected a file name"
    for parent in (p if folder else p.parent, *p.parents):
        if parent.exists():
            if not parent.is_dir():
                return f"{flag} {path}: {parent} is a file, not a directory"
            if not os.access(parent, os.W_OK | os.X_OK):
                return f"{flag} {path}: {parent} is not writable"
            return None
    return None
