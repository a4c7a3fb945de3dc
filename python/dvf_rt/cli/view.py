"""dvf-rt view: a run shown in 3D. A 3D animation (GIF) of a daemon's log or of the built-in
scenario run in-process; or, in rerun's viewer served on this host (docs/logs.md), a log
(LOG --rerun) or the daemon running on the bus (--live).
Exit codes: 0 written (or served until Ctrl-C), 1 the run cannot be shown, 2 bad arguments,
3 the viewer or LCM could not start."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from ..channels import PROXY_STATE_CHANNEL
from .common import (
    add_key_options,
    add_lcm_option,
    as_typed,
    handled,
    in_user_terms,
    open_lcm,
    output_problem,
    stop_on_signals,
)
from .scenario_options import add_scenario_options, scenario_from

WEB_PORT = 9090  # rerun's web viewer [tcp port]
GRPC_PORT = 9876  # rerun's data server, bound to 127.0.0.1 only [tcp port]


def add_parser(sub) -> None:
    p = sub.add_parser("view", help="a run in 3D: a GIF, or live in rerun's web viewer (--live)")
    p.add_argument("log", nargs="?", help="a daemon's LCM log (default: simulate the scenario)")
    p.add_argument("--gif", default="out/dvf_view.gif", help="the animation to write")
    p.add_argument("--fps", type=float, default=15.0, help="frames per second of the GIF")
    p.add_argument("--speed", type=float, default=1.0, help="x real time")
    p.add_argument("--trail", type=float, default=1.0, help="the tool's path shown [s]")
    r = p.add_argument_group("rerun's viewer (the daemon live, or LOG with --rerun)")
    r.add_argument("--live", action="store_true", help="the daemon running on the bus, live")
    r.add_argument("--rerun", action="store_true", help="LOG in rerun's viewer, not a GIF")
    r.add_argument(
        "--web-port", type=int, default=WEB_PORT, help=f"the web viewer's port (default {WEB_PORT})"
    )
    r.add_argument(
        "--grpc-port",
        type=int,
        default=GRPC_PORT,
        help=f"the data server's port, on 127.0.0.1 (default {GRPC_PORT})",
    )
    r.add_argument("--save", default=None, metavar="RRD", help="also write the recording here")
    r.add_argument(
        "--overwrite",
        action="store_true",
        help="overwrite --save's file (here --force is the scenario's hand force)",
    )
    r.add_argument("--no-serve", action="store_true", help="with --save: write, serve nothing")
    r.add_argument(
        "--stop-after",
        type=float,
        default=None,
        metavar="S",
        help="with --live: stop after S seconds (default: at Ctrl-C)",
    )
    r.add_argument("--run-id", type=int, default=None, help="the run shown (default: the first)")
    r.add_argument(
        "--rate",
        type=float,
        default=50.0,
        help="3D scenes per second of run time (default 50) [Hz]",
    )
    add_key_options(r, None)
    add_lcm_option(r)
    add_scenario_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.live or args.rerun:
        return in_rerun(args)
    given = [f for f in ("save", "no_serve", "stop_after", "run_id") if getattr(args, f)]
    if given:
        flag = "--" + given[0].replace("_", "-")
        print(f"dvf-rt view: {flag} is rerun's: with --live or LOG --rerun", file=sys.stderr)
        return 2
    from ..view import frames_from_log, frames_from_sim, view

    if not (args.fps > 0 and args.speed > 0 and args.trail >= 0):
        print(
            f"dvf-rt view: --fps {args.fps} --speed {args.speed} --trail {args.trail}: "
            "expected fps > 0, speed > 0, trail >= 0",
            file=sys.stderr,
        )
        return 2
    try:
        if args.log:
            from ..runlog import load_run

            if not Path(args.log).exists():
                print(f"dvf-rt view: {args.log}: no such file", file=sys.stderr)
                return 2
            frames = frames_from_log(load_run(Path(args.log)))
        else:
            try:
                s = scenario_from(args)
                run = s.run()
            except ValueError as err:
                print(f"dvf-rt view: {in_user_terms(str(err), as_typed(args))}", file=sys.stderr)
                return 2
            frames = frames_from_sim(run, s)
        n = view(
            frames, Path(args.gif), args.fps, args.speed, args.trail, progress=shown_to(sys.stderr)
        )
    except ValueError as err:
        print(f"dvf-rt view: {err}", file=sys.stderr)
        return 1
    print(f"dvf-rt view: wrote {args.gif} ({n} frames)")
    return 0


def shown_to(stream):
    """A progress callback for view(): "frame k of n" on a terminal every tenth of the frames
    (nothing where the stream is not one)."""
    if not stream.isatty():
        return None

    def progress(done: int, total: int) -> None:
        if done + 1 == total or (done + 1) % max(1, total // 10) == 0:
            end = "\n" if done + 1 == total else ""
            print(f"\rdvf-rt view: frame {done + 1} of {total}", end=end, file=stream, flush=True)

    return progress


def refusal(args: argparse.Namespace) -> str | None:
    """What is wrong with the rerun options, said as the user wrote them; None: nothing."""
    if args.live and args.log:
        return f"--live shows the daemon on the bus, {args.log} a log: not both"
    if not args.live and not args.log:
        return "--rerun shows a LOG: give one, or --live for the daemon on the bus"
    for name in ("web_port", "grpc_port"):
        port = getattr(args, name)
        if not 0 < port < 65536:
            return f"--{name.replace('_', '-')} {port}: expected a tcp port, 1-65535"
    if args.web_port == args.grpc_port:
        return f"--web-port and --grpc-port are both {args.web_port}: expected two ports"
    if args.no_serve and not args.save:
        return "--no-serve: nothing would be shown; give --save RRD with it"
    if args.stop_after is not None and not (
        args.live and math.isfinite(args.stop_after) and args.stop_after > 0
    ):
        return f"--stop-after {args.stop_after}: expected a time > 0 [s], with --live"
    if not (math.isfinite(args.rate) and args.rate > 0):
        return f"--rate {args.rate}: expected a rate > 0 [Hz]"
    if not (math.isfinite(args.trail) and args.trail >= 0):
        return f"--trail {args.trail}: expected a time >= 0 [s]"
    if args.log and not Path(args.log).is_file():
        return f"{args.log}: no such file"
    if args.save:
        save = Path(args.save)
        if save.exists() and not args.overwrite:
            return f"--save {save}: exists; pass --overwrite to replace it"
        return output_problem(args.save, "--save")
    return None


def in_rerun(args: argparse.Namespace) -> int:
    """LOG (--rerun) or the bus (--live) into rerun's viewer: served on this host until
    Ctrl-C (or --stop-after), and/or written to --save."""
    why = refusal(args)
    if why:
        print(f"dvf-rt view: {why}", file=sys.stderr)
        return 2
    try:
        import rerun as rr
        import rerun.sinks as sinks
    except ImportError:
        print(
            "dvf-rt view: rerun's viewer needs rerun-sdk: pip install 'dvf-rt[live]'",
            file=sys.stderr,
        )
        return 3
    from ..live_view import RunView, blueprint, show_log, subscribe

    rec = rr.RecordingStream("dvf_rt")
    chosen, server = [], None
    if args.save:
        Path(args.save).parent.mkdir(parents=True, exist_ok=True)
        chosen.append(sinks.FileSink(str(args.save)))
    try:
        if not args.no_serve:
            server = sinks.GrpcServerSink("127.0.0.1", args.grpc_port)
            chosen.append(server)
        rec.set_sinks(*chosen)
        rec.send_blueprint(blueprint(args.live))
        shown = RunView(rec, run_id=args.run_id, trail=args.trail, rate=args.rate)
        if server is not None:
            rr.serve_web_viewer(web_port=args.web_port, open_browser=False, connect_to=server.uri)
    except (RuntimeError, OSError) as err:
        print(
            f"dvf-rt view: the viewer could not start (ports --web-port {args.web_port}, "
            f"--grpc-port {args.grpc_port} in use?): {err}",
            file=sys.stderr,
        )
        return 3
    if server is not None:
        from urllib.parse import quote

        url = f"http://127.0.0.1:{args.web_port}/?url={quote(server.uri, safe='')}"
        print(
            f"dvf-rt view: the viewer is at {url} (add &renderer=webgl where WebGPU fails)",
            flush=True,
        )
    stopped = stop_on_signals()
    if args.live:
        # with --daemon-key-file, only the daemon's signed status and records are shown
        lc = open_lcm(args.lcm_url, "dvf-rt view", args, daemon_outputs=(PROXY_STATE_CHANNEL,))
        subscribe(lc, shown)
        print("dvf-rt view: ready", flush=True)
        end = math.inf if args.stop_after is None else time.monotonic() + args.stop_after
        while not stopped() and time.monotonic() < end and handled(lc, 100, stopped):
            pass
    else:
        try:
            show_log(shown, Path(args.log))
        except ValueError as err:
            print(f"dvf-rt view: {args.log}: {err}", file=sys.stderr)
            return 1
    rec.flush()
    cycles = shown.shown.get(PROXY_STATE_CHANNEL, 0)
    what = f"run {shown.run_id}" if shown.run_id is not None else "no daemon run"
    print(
        f"dvf-rt view: {what}: {cycles} cycles shown"
        + (f", recording in {args.save}" if args.save else ""),
        flush=True,
    )
    if args.log and server is not None:
        print("dvf-rt view: serving until Ctrl-C", flush=True)
        while not stopped():
            time.sleep(0.1)
    if cycles == 0:
        print("dvf-rt view: no proxy_state_t of the run was heard or logged", file=sys.stderr)
        return 1
    return 0
