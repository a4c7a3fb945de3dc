"""Verification of a run's log: structure (logfile.scan), every message decodes, the
manifest's sha256 and counts, gaps in each channel's seq."""

from __future__ import annotations

import hashlib
import json
import struct
from pathlib import Path

from .logfile import scan
from .runlog import message_types


def sender(m) -> tuple:
    """Who counts a message's seq, as far as the message says: a daemon run (run_id), a
    component's heartbeat, a requester (the console's tools number their requests each, and
    an enabling device its ENABLE heartbeat apart from them)."""
    who = tuple(getattr(m, a) for a in ("run_id", "component", "requester") if hasattr(m, a))
    return who + ((m.command == m.ENABLE,) if hasattr(m, "ENABLE") else ())


def verify(path: Path) -> dict:
    """Findings: {"events", "damage" (str or None), "undecodable" [(event, offset, channel)],
    "manifest" [problems], "seq_gaps" {channel: lost, summed over its senders}, "intact"
    bool (nothing damaged), "complete" bool (intact, and no message missing by seq)}."""
    path = Path(path)
    s = scan(path)
    types = message_types()
    undecodable, counts, last_seq, gaps = [], {}, {}, {}
    for e in s.events:
        counts[e.channel] = counts.get(e.channel, 0) + 1
        cls = types.get(e.channel)
        if cls is None:
            continue
        try:
            m = cls.decode(e.data)
        except (ValueError, OSError, struct.error):
            undecodable.append((e.number, e.offset, e.channel))
            continue
        key = (e.channel, sender(m))
        prev = last_seq.get(key)
        if prev is not None and m.seq > prev + 1:
            gaps[e.channel] = gaps.get(e.channel, 0) + int(m.seq - prev - 1)
        last_seq[key] = m.seq
    problems = []
    manifest_path = Path(str(path) + ".json")
    if manifest_path.exists():
        manifest = json.loads(manifest_path.read_text())
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
        if manifest.get("sha256") != digest:
            problems.append(
                "sha256 differs from the manifest's: the log changed after it was written"
            )
        for channel, entry in manifest.get("channels", {}).items():
            have = counts.get(channel, 0)
            if have != entry.get("count", have):
                problems.append(
                    f"{channel}: the manifest counts {entry['count']} messages, the "
                    f"intact log holds {have} ({entry['count'] - have} lost)"
                )
    else:
        problems.append("no manifest (not written by dvf-rt log): sha256 and counts not checked")
    intact = (
        s.damage is None
        and not undecodable
        and not [p for p in problems if not p.startswith("no manifest")]
    )
    return {
        "events": len(s.events),
        "size": s.size,
        "damage": s.damage,
        "damage_offset": s.damage_offset,
        "damage_event": s.damage_event,
        "undecodable": undecodable,
        "manifest": problems,
        "seq_gaps": gaps,
        "counts": counts,
        "intact": intact,
        "complete": intact and not gaps,
    }
