"""The codes the messages carry, by name, from the generated types (lcm_types/*.lcm): the
Python side's one spelling of them."""

from __future__ import annotations

from .lcmtypes import status_t


def constants(message_type, prefix: str) -> dict[str, int]:
    """A generated type's PREFIX* constants by their names without the prefix."""
    return {
        name[len(prefix) :]: value
        for name, value in vars(message_type).items()
        if name.startswith(prefix) and isinstance(value, int)
    }


def safety_names() -> dict[int, str]:
    """status_t's SAFETY_* codes by value (DISARMED, ARMED, HOLD, STOPPED)."""
    return {value: name for name, value in constants(status_t, "SAFETY_").items()}


ARMED = status_t.SAFETY_ARMED
HOLD = status_t.SAFETY_HOLD
