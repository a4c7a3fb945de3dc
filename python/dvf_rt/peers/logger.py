"""The logger peer: channels to a standard LCM log (readable by Debian's lcm-logplayer and by
lcm.EventLog), with a JSON manifest beside it."""

from __future__ import annotations

import hashlib
import json
import platform
import time
from pathlib import Path

from ..channels import (
    DEFAULTS,
    ECG_CHANNEL,
    ENVIRONMENT_TRUTH_CHANNEL,
    OBSERVATION_CHANNEL,
    STATUS_CHANNEL,
)
from ..lcm_io import subscribe
from ..lcmtypes import status_t
from ..wire import field_slice

# every stream of the daemon's, and the imaging's (for the tracker and for scoring), by their
# default names
DVF_CHANNELS = (
    *DEFAULTS.values(),
    OBSERVATION_CHANNEL,
    ECG_CHANNEL,
    ENVIRONMENT_TRUTH_CHANNEL,
)


UTIME_AT = field_slice(status_t, "utime")  # every dvf_lcm type has its utime where status_t has


def message_utime(data: bytes) -> int | None:
    """utime of a dvf_lcm message (the logger's every message: kept cheap)."""
    at = UTIME_AT
    return int.from_bytes(data[at], "big", signed=True) if len(data) >= at.stop else None


def manifest_path(log: Path) -> Path:
    return Path(str(log) + ".json")


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


class Recorder:
    """Writes every message of `channels` to `path` as it arrives, and counts them."""

    def __init__(self, lc, path: Path, channels=DVF_CHANNELS, config: dict | None = None):
        import lcm

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.log = lcm.EventLog(str(self.path), "w", overwrite=True)
        self.config = config or {}
        self.channels = {c: {"count": 0, "first_utime": None, "last_utime": None} for c in channels}
        self.run_id = 0
        self.started = time.time()
        self.lc = lc
        self.subs = [subscribe(lc, c, self.on_message) for c in channels]
        lc.fileno()  # LCM opens its receive socket lazily: open it now, before "ready"

    def on_message(self, channel: str, data: bytes) -> None:
        self.log.write_event(time.time_ns() // 1000, channel, data)
        entry = self.channels[channel]
        entry["count"] += 1
        utime = message_utime(data)
        if utime is not None:
            entry["first_utime"] = utime if entry["first_utime"] is None else entry["first_utime"]
            entry["last_utime"] = utime
        if channel == STATUS_CHANNEL and not self.run_id:
            from ..lcmtypes import status_t

            try:
                self.run_id = status_t.decode(data).run_id
            except (ValueError, OSError):
                pass

    def close(self) -> Path:
        """Closes the log and writes its manifest; returns the manifest's path."""
        from .. import core
        from ..lcmtypes import proxy_state_t

        for s in self.subs:
            self.lc.unsubscribe(s)
        self.log.close()
        manifest = {
            "log": self.path.name,
            "size_bytes": self.path.stat().st_size,
            "sha256": sha256(self.path),
            "run_id": self.run_id,
            # the layout of the daemon's record (proxy_state_t) this version writes and reads
            "record_schema": proxy_state_t.SCHEMA,
            "started_unix": self.started,
            "stopped_unix": time.time(),
            "channels": self.channels,
            "configuration": self.config,
            "versions": {
                "dvf_rt": core.__version__,
                **core.build_info(),
                "python": platform.python_version(),
            },
        }
        out = manifest_path(self.path)
        out.write_text(json.dumps(manifest, indent=2) + "\n")
        return out
