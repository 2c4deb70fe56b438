"""Rich rendering of a session's conversation, shared by the headless demo and transcript replay."""

from __future__ import annotations

from rich.console import Console
from rich.text import Text

from coachbot.session.events import Event

STYLES = {"coach": "bold cyan", "user": "bold green", "system": "dim", "error": "bold red"}


def event_line(event: Event) -> Text | None:
    """Return the chat line for an event, or None for events that are not part of the conversation."""
    d = event.data
    if event.kind == "coach_utterance":
        return Text.assemble(("coach › ", STYLES["coach"]), d["text"])
    if event.kind == "user_turn" and d.get("kind") == "say":
        return Text.assemble(("you   › ", STYLES["user"]), d.get("text", ""))
    if event.kind == "system_message":
        return Text(d["text"], style=STYLES["system"])
    if event.kind == "episode_end":
        return Text(f"— episode over: {d['outcome']} after {d['steps']} steps, return {d['return']:g} —",
                    style=STYLES["system"])
    return None


def print_events(console: Console, events: list[Event], *, steps: bool = False) -> None:
    """Print the conversation lines of ``events``; with ``steps``, also one dim line per world step."""
    for event in events:
        if steps and event.kind == "world_step":
            d = event.data
            slip = " (slipped)" if d.get("slipped") else ""
            pos = d.get("position")
            # events keep 0-based cells; people read them counted from 1, as the coach says them
            if "tilt" in d and isinstance(pos, list):  # the tabletop: the cup's place in cm and its tilt
                where = f"x {pos[0]} cm, y {pos[1]} cm, tilt {d['tilt']:g}°"
            elif isinstance(pos, list) and len(pos) == 2:
                where = f"row {pos[0] + 1}, column {pos[1] + 1}"
            else:
                where = pos
            console.print(Text(f"  step {d.get('step', '?')}: {d.get('action', '?')} → {where}{slip}", style="dim"))
            continue
        line = event_line(event)
        if line is not None:
            console.print(line)
