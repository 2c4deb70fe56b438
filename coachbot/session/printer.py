"""Rich rendering of a session's conversation, shared by the headless demo and transcript replay."""

from __future__ import annotations

import json

from rich.console import Console
from rich.text import Text

from coachbot.errors import printable
from coachbot.session.events import Event

STYLES = {"coach": "bold cyan", "user": "bold green", "system": "dim", "error": "bold red"}


def _text(d: dict, key: str) -> str:
    """A field of an event as printable text: a log is data, never terminal commands (no escapes)."""
    value = d.get(key, "?")
    return printable(value if isinstance(value, str) else json.dumps(value, default=str))


def _number(value: object) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else _text({"v": value}, "v")


def event_line(event: Event) -> Text | None:
    """Return the chat line for an event, or None for events that are not part of the conversation.

    A damaged event (a field missing or of the wrong type) prints what it has, never raises.
    """
    d = event.data
    if event.kind == "coach_utterance":
        return Text.assemble(("coach › ", STYLES["coach"]), _text(d, "text"))
    if event.kind == "user_turn" and d.get("kind") == "say":
        return Text.assemble(("you   › ", STYLES["user"]), printable(d.get("text", "")))
    if event.kind == "system_message":
        return Text(_text(d, "text"), style=STYLES["system"])
    if event.kind == "episode_end":
        return Text(f"— episode over: {_text(d, 'outcome')} after {_text(d, 'steps')} steps, "
                    f"return {_number(d.get('return', '?'))} —", style=STYLES["system"])
    return None


def print_events(console: Console, events: list[Event], *, steps: bool = False) -> None:
    """Print the conversation lines of ``events``; with ``steps``, also one dim line per world step."""
    for event in events:
        if steps and event.kind == "world_step":
            d = event.data
            slip = " (slipped)" if d.get("slipped") else ""
            pos = d.get("position")
            numbers = isinstance(pos, list) and len(pos) >= 2 and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in pos[:2])
            # events keep 0-based cells; people read them counted from 1, as the coach says them
            if "tilt" in d and numbers:  # the tabletop: the cup's place in cm and its tilt
                where = f"x {pos[0]} cm, y {pos[1]} cm, tilt {_number(d['tilt'])}°"
            elif numbers and len(pos) == 2:
                where = f"row {pos[0] + 1}, column {pos[1] + 1}"
            else:
                where = printable(pos)
            console.print(Text(f"  step {_text(d, 'step')}: {_text(d, 'action')} → {where}{slip}", style="dim"))
            continue
        line = event_line(event)
        if line is not None:
            console.print(line)
