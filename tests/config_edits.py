"""Configurations edited for a test: a deep copy with some values replaced."""

from __future__ import annotations

import copy


def edited(config: dict, *edits: tuple[tuple, object]) -> dict:
    """A deep copy of ``config`` with each ``(path, value)`` of ``edits`` set in turn;
    ``path`` is the keys (and list indices) from the top, the last one the key to set."""
    out = copy.deepcopy(config)
    for path, value in edits:
        node = out
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = copy.deepcopy(value)
    return out
