"""Phrasing pieces every scenario's question-answering module shares.

The ``*_questions.py`` modules answer why-not, what-if and the policy queries. Their coach lines are
varied templates; the pieces inside a line (a cell, a list, "it also claims 3 other cells") are the
first variant of their key and spend no randomness, so asking never shifts the talk generator. A
session ``s`` here is any :class:`Speaker`.
"""

from __future__ import annotations

from typing import Any, Protocol

from coachbot.dialogue.templates import Templates, Utterance


class Speaker(Protocol):
    """What every answer may use of a session: the public face of
    :class:`~coachbot.scenarios.conversation.Conversation`. An answering module names what else it
    reads in its ``USES``; tests/test_answering_protocol.py checks that each session that answers
    through it has those members, and that no answer touches a private one."""

    templates: Templates
    condition: str
    domain: Any

    @property
    def finished(self) -> bool: ...

    def say(self, key: str, *, intent: str | None = None, highlight: Any = (), remember: bool = True,
            **fields: Any) -> Utterance: ...

    def fixed(self, key: str, **fields: Any) -> str: ...

    def emit(self, kind: str, data: dict[str, Any]) -> None: ...

    def why(self) -> None: ...


def fixed(s: Speaker, key: str, **fields: Any) -> str:
    """The first variant of ``key``, filled with the capitalising formatter (:meth:`Templates.fixed`)."""
    return s.templates.fixed(key, **fields)


def count(s: Speaker, noun: str, n: int) -> str:
    """"1 cell", "4 cells", "no cells": ``count_<noun>`` with its ``_one`` / ``_zero`` forms when the
    dialogue files have them (``dialogues/spear.toml``)."""
    key = f"count_{noun}" + ("_zero" if n == 0 else "_one" if n == 1 else "")
    return fixed(s, key if s.templates.has(key) else f"count_{noun}", n=n)


def steps(s: Speaker, n: float) -> str:
    """"1 step", "12 steps", "11.5 steps" (``spear_steps_one`` / ``spear_steps``)."""
    return fixed(s, "spear_steps_one") if n == 1 else fixed(s, "spear_steps", n=f"{n:g}")


def join(s: Speaker, items: list[str], and_key: str = "list_and") -> str:
    """``a``, ``a and b``, ``a, b and c``, with the dialogue file's joiner under ``and_key``."""
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + fixed(s, and_key) + items[-1]


def over(s: Speaker, update, others, key: str = "desc_over", **fields: Any) -> str:
    """How many states a description claims where the policy does something else ("" for none).

    A ``key + "_one"`` template, when the dialogue file has one, says the singular.
    """
    n = len(set(update.states) & set(others))
    if not n:
        return ""
    if n == 1 and s.templates.has(key + "_one"):
        return fixed(s, key + "_one", **fields)
    return fixed(s, key, n=n, **fields)


def dnf(s: Speaker, update, cells_key: str = "cells_phrase") -> str:
    """A SPEAR-IP description in words; a bare list of cells (style C1) goes inside ``cells_key``."""
    if update.style != "C1":
        return update.dnf
    return fixed(s, cells_key + "_one" if len(update.states) == 1 else cells_key, cells=update.dnf)


def cover_numbers(update, targets: list[int], others: list[int]) -> dict[str, Any]:
    """The figures of a description, for the ``question`` event."""
    return {"targets": len(targets), "others": len(others), "style": update.style, "dnf": update.dnf,
            "predicates": list(update.predicates), "claimed_others": len(set(update.states) & set(others)),
            "understatement": update.understatement}


def record(s: Speaker, intent: str, slots: dict[str, str], **numbers: Any) -> None:
    """Log the figures an answer is phrased from, so an evaluation can check it (event ``question``)."""
    s.emit("question", {"intent": intent, "slots": dict(slots), "numbers": numbers})
