"""Putting RARE's numbers into words for the ``sudoku`` and ``two-rewards`` sessions.

Every phrase comes from ``dialogues/sudoku.toml`` or ``dialogues/rare.toml``. Sub-phrases (a
cell, a row, the reason a board breaks) use the first variant of their key and spend no
randomness, so only whole coach lines draw from the session's talk generator.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coachbot.dialogue.templates import Templates
from coachbot.mind.factors import HypothesisSpace


def phrase(templates: Templates, key: str, **fields: Any) -> str:
    """The first variant of ``key`` filled with ``fields`` (plain ``{slot}`` only)."""
    return templates.fixed(key, **fields)


def join_names(templates: Templates, names: list[str]) -> str:
    """``a``, ``a and b``, ``a, b and c`` with the dialogue file's word for "and"."""
    word = phrase(templates, "and") if templates.has("and") else "and"
    if len(names) <= 1:
        return "".join(names)
    return ", ".join(names[:-1]) + f" {word} " + names[-1]


def guess_line(templates: Templates, space: HypothesisSpace, posterior: np.ndarray, moves: int, *,
               watch: bool, prefix: str = "") -> str:
    """The coach's best guess about the player's comprehension, in words."""
    if space.n == 0 or moves == 0:
        key = prefix + "guess_nothing"
        return phrase(templates, key + "_watch" if watch and templates.has(key + "_watch") else key)
    h = int(np.argmax(posterior))
    p = f"{100 * float(posterior[h]):.0f}"
    names = {f.id: f.name for f in space.factors}
    missing = [names[i] for i in space.missing(h)]
    imagined = [f.name for i, f in enumerate(space.factors) if f.imagined and h >> i & 1]
    suffix = "_watch" if watch else ""
    if imagined and templates.has(prefix + "guess_imagines"):
        key = "guess_imagines" if missing else "guess_all_imagines"
        return phrase(templates, prefix + key + suffix, p=p, missing=join_names(templates, missing),
                      imagined=join_names(templates, imagined))
    if missing:
        return phrase(templates, prefix + "guess_lacks" + suffix, p=p, missing=join_names(templates, missing))
    return phrase(templates, prefix + "guess_all" + suffix, p=p)


def percent(p: float) -> str:
    return f"{100 * p:.0f}"


def compliance_appendix(domain: Any, compliance: Any) -> str:
    """The compliance model a session used, as text appended to the domain file it attaches to its
    log, when the domain file gives none (so the log replays on its own); else nothing."""
    if domain.compliance is not None:
        return ""
    return "\n# Appended by coachbot: the compliance model this session used.\n" + compliance.to_toml()
