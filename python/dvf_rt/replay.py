"""Replay of a daemon's log through the same real-time cycle: the inputs each tick used (recorded
in proxy_state_t: joint sample and environment state by seq, their times on the run clock, the
configuration in effect, HOLD) are fed to an RtCycle built from the daemon's own configuration,
and its outputs compared with the recorded ones. The loop runs in C++ (dvf-rt-replay, the daemon
layer's log reader and cycle), so a 10-minute log replays in seconds."""

from __future__ import annotations

import json
import signal
import subprocess
import tempfile
from pathlib import Path

from .lcm_io import tool_path


def recorded_configuration(log: Path) -> tuple[str | None, str]:
    """The daemon's effective configuration recorded in the log's manifest (dvf-rt up records
    it), or None; and where the replay's settings come from, in words."""
    manifest = Path(str(log) + ".json")
    text = None
    if manifest.exists():
        text = json.loads(manifest.read_text()).get("configuration", {}).get("text")
    if not text:
        return None, (
            "no daemon configuration recorded (not a dvf-rt up log): the defaults are "
            "assumed and the start pose is the first proxy state's (exact for the identity)"
        )
    return text, f"the daemon configuration recorded in {manifest.name}"


class ReplayCrashed(RuntimeError):
    """dvf-rt-replay itself failed (a signal, a sanitizer's abort, an exit code it does not
    have): a fault of the replay, never an answer about the log."""


def replay(log: Path, keys: Path | None = None) -> dict:
    """Replays `log` on the configuration its manifest records. Returns dvf-rt-replay's result:
    "recorded_cycles" (control cycles of the run in the log), "cycles" (of them compared),
    "ticks", "max_diff" ({field: largest |recorded - replayed|}), "stopped" (why it ended
    early, or None), "events", "damage" (or None), "damage_offset", "damage_event",
    "run_seconds" (of the run replayed), "seconds" (the replay took), "signed" (the run's
    records carry tags), "tags" (with `keys`, the deployment's key folder: {"checked",
    "refused", "first_refused"} over every input the run took and every record it published;
    else None) and "settings_from".
    Raises ValueError, saying why, for a log that cannot be replayed (dvf-rt-replay's exit 1),
    and ReplayCrashed when the replay itself crashed."""
    text, source = recorded_configuration(log)
    with tempfile.NamedTemporaryFile("w", suffix=".toml") as config:
        args = [str(tool_path("dvf-rt-replay")), str(log)]
        if keys is not None:
            args += ["--keys", str(keys)]
        if text:
            config.write(text)
            config.flush()
            args += ["--config", config.name]
        else:
            args.append("--start-from-log")
        done = subprocess.run(args, capture_output=True, text=True, check=False)
    if done.returncode < 0:
        name = signal.Signals(-done.returncode).name
        raise ReplayCrashed(f"dvf-rt-replay was killed by {name}: {done.stderr.strip()[-500:]}")
    if done.returncode in (1, 2):  # a log it cannot replay, or keys it cannot read
        raise ValueError(done.stderr.strip().removeprefix("dvf-rt-replay: "))
    if done.returncode != 0:
        raise ReplayCrashed(
            f"dvf-rt-replay exited with {done.returncode}: {done.stderr.strip()[-500:]}"
        )
    result = json.loads(done.stdout)
    result["settings_from"] = source
    return result
