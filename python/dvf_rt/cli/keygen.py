"""dvf-rt keygen --role ROLE PATH: a random 32-byte key for one role, mode 0600.
dvf-rt keygen --deployment DIR: every role's key in DIR, what dvf-rtd's security.keys names.
Exit codes: 0 written, 2 bad arguments or a file already there (unless --force)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_parser(sub) -> None:
    from ..security import ROLES

    p = sub.add_parser("keygen", help="write a role's key (or a deployment's keys)")
    p.add_argument("path", help="the key file (with --role) or the folder (--deployment)")
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--role", choices=ROLES, help="the role the key is for")
    group.add_argument("--deployment", action="store_true", help="every role's key in PATH")
    p.add_argument("--force", action="store_true", help="overwrite an existing key")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..security import ROLES, keygen

    path = Path(args.path)
    targets = [path / f"{r}.key" for r in ROLES] if args.deployment else [path]
    taken = [t for t in targets if t.exists()]
    if taken and not args.force:
        print(f"dvf-rt keygen: {taken[0]} exists; pass --force to replace it", file=sys.stderr)
        return 2
    if args.deployment:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
    elif not path.parent.is_dir():
        print(f"dvf-rt keygen: {path.parent}: no such directory", file=sys.stderr)
        return 2
    for t in targets:
        keygen(t, force=args.force)
        print(f"dvf-rt keygen: wrote {t} (mode 0600)")
    return 0
