"""Names renamed to carry their frames (g -> X_WT, g_d -> X_WD, V_d -> V_WD): the old ones
work for one release and warn (DeprecationWarning)."""

from __future__ import annotations

import warnings


class RenamedKeys(dict):
    """A dict that still answers `d[old]` with `d[new]`, warning; `in`, get() and iteration
    see the new keys only."""

    def __init__(self, items, renamed: dict, where: str):
        super().__init__(items)
        self._renamed, self._where = dict(renamed), where

    def __missing__(self, key):
        new = self._renamed.get(key)
        if new is None:
            raise KeyError(key)
        warnings.warn(
            f"{self._where}: {key!r} is deprecated, use {new!r}", DeprecationWarning, stacklevel=2
        )
        return self[new]
