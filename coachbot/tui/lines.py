"""The TUI's own words (hints, status words, key labels, the legend), from ``dialogues/tui.toml``.

These are fixed interface lines, not the coach's speech: each key has one variant, rendered with
the same template machinery as the coach's lines (so ``{slot}`` and ``{Slot}`` work the same way).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from coachbot.dialogue.templates import Templates, load_templates


@lru_cache(maxsize=1)
def tui_templates() -> Templates:
    """The parsed ``dialogues/tui.toml`` (loaded once)."""
    return load_templates("tui")


def line(key: str, **fields: Any) -> str:
    """The line ``key`` of ``dialogues/tui.toml`` with ``fields`` filled in.

    Raises:
        KeyError: ``key`` is not in ``dialogues/tui.toml``.
    """
    # Each key has one variant: the fixed phrase (no generator, so numpy is not needed to paint).
    return tui_templates().fixed(key, **fields)
