"""Scripted sessions in ``transcripts/*.toml``: scenario, seed, the user's turns, the coach lines expected.

Format::

    [transcript]
    scenario = "evacuation"      # a scenario id, "id:name" for another domain file, or a path
    seed = 7
    condition = "coach"          # optional; the scenario's default otherwise
    description = "..."          # optional
    start = ["..."]              # coach lines expected when the session starts

    [[turn]]
    tick = 3                     # advance 3 steps ("end" = until the episode ends) ...
    coach = ["..."]              # ... and the coach lines expected meanwhile, in order

    [[turn]]
    say = "why?"                 # or say something
    coach = ["..."]

``coach`` may be omitted to leave a turn unchecked. Turns are numbered from 1 in file order.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass
from pathlib import Path

from coachbot.errors import InvalidTranscript, load_input

_TOP_KEYS = {"scenario", "seed", "condition", "description", "start"}
_TURN_KEYS = {"tick", "say", "coach"}


@dataclass(frozen=True)
class TranscriptTurn:
    """One scripted turn: ``kind`` is ``tick`` (with ``count``; 0 means until the end) or ``say``."""

    kind: str
    text: str = ""
    count: int = 1
    expect: tuple[str, ...] | None = None


@dataclass(frozen=True)
class Transcript:
    path: str
    scenario: str
    seed: int
    condition: str | None
    description: str
    start: tuple[str, ...] | None
    turns: tuple[TranscriptTurn, ...]


def _lines(value, path: str, turn: int | None, key: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise InvalidTranscript(path, f"`{key}` must be a list of strings (the coach lines expected), got {value!r}",
                                turn=turn)
    return tuple(value)


def parse_transcript(text: str, path: str = "<string>") -> Transcript:
    """Parse and validate a transcript; raise :class:`InvalidTranscript` naming the turn on any problem."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InvalidTranscript(path, f"not valid TOML: {exc}") from exc
    extra = set(data) - {"transcript", "turn"}
    if extra:
        raise InvalidTranscript(path, f"unknown top-level keys {sorted(extra)}; expected [transcript] and [[turn]]")
    head = data.get("transcript")
    if not isinstance(head, dict):
        raise InvalidTranscript(path, "missing [transcript] table with scenario and seed")
    unknown = set(head) - _TOP_KEYS
    if unknown:
        raise InvalidTranscript(path, f"unknown keys in [transcript]: {sorted(unknown)}; expected {sorted(_TOP_KEYS)}")
    scenario = head.get("scenario")
    if not isinstance(scenario, str) or not scenario:
        raise InvalidTranscript(path, f"[transcript] scenario must be a scenario id, got {scenario!r}")
    seed = head.get("seed")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise InvalidTranscript(path, f"[transcript] seed must be a non-negative integer, got {seed!r}")
    condition = head.get("condition")
    if condition is not None and not isinstance(condition, str):
        raise InvalidTranscript(path, f"[transcript] condition must be a string, got {condition!r}")
    description = head.get("description", "")
    if not isinstance(description, str):
        raise InvalidTranscript(path, f"[transcript] description must be a string, got {description!r}")
    start = _lines(head["start"], path, None, "start") if "start" in head else None
    raw_turns = data.get("turn", [])
    if not isinstance(raw_turns, list):
        raise InvalidTranscript(path, "turns must be written as [[turn]] tables")
    turns = []
    for number, raw in enumerate(raw_turns, start=1):
        if not isinstance(raw, dict):
            raise InvalidTranscript(path, f"expected a table, got {raw!r}", turn=number)
        unknown = set(raw) - _TURN_KEYS
        if unknown:
            raise InvalidTranscript(path, f"unknown keys {sorted(unknown)}; expected tick or say, and coach",
                                    turn=number)
        expect = _lines(raw["coach"], path, number, "coach") if "coach" in raw else None
        if ("tick" in raw) == ("say" in raw):
            raise InvalidTranscript(path, "each turn needs exactly one of `tick` or `say`", turn=number)
        if "say" in raw:
            if not isinstance(raw["say"], str):
                raise InvalidTranscript(path, f"`say` must be a string, got {raw['say']!r}", turn=number)
            turns.append(TranscriptTurn("say", text=raw["say"], expect=expect))
            continue
        tick = raw["tick"]
        if tick == "end":
            count = 0
        elif isinstance(tick, int) and not isinstance(tick, bool) and tick >= 1:
            count = tick
        else:
            raise InvalidTranscript(path, f"`tick` must be a positive integer or \"end\", got {tick!r}", turn=number)
        turns.append(TranscriptTurn("tick", count=count, expect=expect))
    return Transcript(path, scenario, seed, condition, description, start, tuple(turns))


def load_transcript(path: str | Path) -> Transcript:
    return load_input(path, parse_transcript, InvalidTranscript)


def dump_transcript(t: Transcript, start: list[str], per_turn: list[list[str]]) -> str:
    """Write ``t`` back as TOML with the given expected lines (used by ``replay --update``)."""
    q = json.dumps  # a JSON string is a valid TOML basic string
    out = ["[transcript]", f"scenario = {q(t.scenario)}", f"seed = {t.seed}"]
    if t.condition:
        out.append(f"condition = {q(t.condition)}")
    if t.description:
        out.append(f"description = {q(t.description)}")
    out.append("start = [" + ", ".join(q(s) for s in start) + "]")
    for turn, lines in zip(t.turns, per_turn):
        out += ["", "[[turn]]"]
        if turn.kind == "say":
            out.append(f"say = {q(turn.text)}")
        else:
            out.append(f"tick = {q('end') if turn.count == 0 else turn.count}")
        out.append("coach = [" + "".join(f"\n  {q(s)}," for s in lines) + ("\n]" if lines else "]"))
    return "\n".join(out) + "\n"
