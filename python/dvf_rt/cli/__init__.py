"""The dvf-rt command line: one module per command."""

from __future__ import annotations

import argparse

from .. import core
from . import (
    arm,
    bench,
    calibrate,
    configure,
    device,
    env,
    experiment,
    export,
    info,
    keygen,
    log,
    replay,
    report,
    robot,
    sim,
    status,
    track,
    up,
    view,
)

COMMANDS = (
    info,
    sim,
    up,
    env,
    track,
    device,
    robot,
    calibrate,
    arm,
    status,
    configure,
    keygen,
    log,
    replay,
    report,
    export,
    view,
    experiment,
    bench,
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="dvf-rt", description=__doc__)
    parser.add_argument("--version", action="version", version=f"dvf_rt {core.__version__}")
    verbose = {"action": "store_true", "help": "the traceback of an internal error"}
    parser.add_argument("-v", "--verbose", **verbose)
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        before = set(sub.choices)
        command.add_parser(sub)
        for name in set(sub.choices) - before:  # --help opens with the module's own text
            sub.choices[name].description = sub.choices[name].description or command.__doc__
    for name, command in sub.choices.items():  # after the command too: dvf-rt up -v
        command.add_argument("-v", "--verbose", dest=f"verbose_{name}", **verbose)
    return parser


def suggest(word: str, options) -> str:
    """ "; did you mean X?" for the option or command closest to `word`, or ""."""
    import difflib

    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f"; did you mean {close[0]}?" if close else ""


def parse(argv: list[str] | None) -> argparse.Namespace:
    """The arguments; a mistyped command or option is refused by the parser it belongs to (its
    own usage, exit 2), with the closest spelling suggested."""
    import sys

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    argv = sys.argv[1:] if argv is None else argv
    first = next((a for a in argv if not a.startswith("-")), None)
    if first is not None and first not in sub.choices:
        parser.error(f"unknown command {first!r}{suggest(first, sub.choices)}")
    args, extra = parser.parse_known_args(argv)
    if extra:
        command = sub.choices[args.command]
        options = [o for a in command._actions for o in a.option_strings]
        word = extra[0].split("=", 1)[0]
        command.error(f"unrecognized arguments: {' '.join(extra)}{suggest(word, options)}")
    return args


def main(argv: list[str] | None = None) -> int:
    """Exit codes: 0 done, 1 the command ran and failed, 2 bad arguments or configuration; a
    closed output pipe (dvf-rt report LOG | head) ends quietly with 141, as SIGPIPE would;
    Ctrl-C outside a command's own handling 130; an internal error (a bug in dvf-rt) 70, said
    in one line, its traceback with -v."""
    import os
    import sys
    import traceback

    from ..supervision import follow_supervisor

    follow_supervisor()  # a peer of dvf-rt up stops when up does
    args = None
    try:
        args = parse(argv)
        code = args.func(args)
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no error at exit
        return 141
    except KeyboardInterrupt:
        return 130
    except Exception as err:  # noqa: BLE001 - the last word on a bug, never a user's mistake
        if args is None or args.verbose or getattr(args, f"verbose_{args.command}", False):
            traceback.print_exc()
        else:
            print(
                f"dvf-rt {args.command}: internal error: {type(err).__name__}: {err} (a bug in "
                "dvf-rt; -v shows its traceback)",
                file=sys.stderr,
            )
        return 70
