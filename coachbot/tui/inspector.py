"""The inspector panel: the live numbers behind the coach's last decisions.

It shows, from the runner's events, the last ``decision`` (speak or stay silent, the reason, and
its numbers), with a one-line summary where the scenario's numbers have a known shape: SPEAR's
case, cover and objective; RARE's benefit against cost; the search games' V(J) against C(J). Then
the last ``comprehension`` (RARE's posterior, top hypotheses), ``justification`` and
``recommendation``, each as ``key: value`` lines, and last the turn manager's account of the latest
turn (what spoke, what waits, each stay-silent decision with its numbers). It reads only events, so it works for any
scenario and never touches session state.
"""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import VerticalScroll
from textual.widgets import Static

from coachbot.dialogue.turn_manager import explain_plan
from coachbot.explain.guard import describe as guard_lines
from coachbot.session.events import Event
from coachbot.tui.lines import line

#: Event kinds shown after the decision, in this order.
DETAIL_KINDS = ("comprehension", "justification", "recommendation")
TOP_HYPOTHESES = 3


def _fmt(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        return f"[{len(value)}]" if len(value) > 4 else "[" + ", ".join(_fmt(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_fmt(v)}" for k, v in list(value.items())[:4]) + (", ...}" if len(value) > 4 else "}")
    return str(value)


def _shown(value: Any) -> str:
    """A number for a one-liner; a dash when the decision did not compute it."""
    return "\u2014" if value is None else _fmt(value)


def summary(numbers: dict) -> str | None:
    """A scenario-aware one-liner for a decision's numbers, or None when the shape is unknown.

    Example:
        >>> summary({"V": 3.4141, "C": 1.5})
        'V(J) 3.414 against C(J) 1.5'
    """
    if "V" in numbers and "C" in numbers:
        return line("inspector_voi", V=_fmt(numbers["V"]), C=_fmt(numbers["C"]))
    if "case" in numbers and "targets" in numbers:
        return line("inspector_spear", case=numbers["case"], targets=numbers["targets"],
                    objective=_shown(numbers.get("objective")))
    if "benefit" in numbers and "cost" in numbers:
        return line("inspector_rare", benefit=_fmt(numbers["benefit"]), cost=_fmt(numbers["cost"]),
                    p_missing=_shown(numbers.get("p_missing")))
    return None


def inspector_lines(events: list[Event]) -> list[Text]:
    """The inspector's lines for a session's events so far (newest decision and details)."""
    last: dict[str, Event] = {}
    for event in events:
        if event.kind == "recommendation" and event.data.get("shown") is False:
            continue  # a suggestion the condition hides (minesweeper heatmap) stays in the log, off the screen
        if event.kind in ("decision", "turn_plan") or event.kind in DETAIL_KINDS:
            last[event.kind] = event
    out = [Text(line("inspector_title"), style="bold")]
    decision = last.get("decision")
    if decision is None and not any(k in last for k in DETAIL_KINDS):
        return out + [Text(line("inspector_empty"), style="dim")]
    if decision is not None:
        data = decision.data
        speak = line("inspector_speak") if data.get("speak") else line("inspector_silent")
        out.append(Text(line("inspector_decision", turn=decision.turn, speak=speak, reason=data.get("reason", "?")),
                        style="bold cyan"))
        numbers = data.get("numbers") or {}
        short = summary(numbers)
        if short is not None:
            out.append(Text(short, style="bold"))
        out += [Text(f"  {k}: {_fmt(v)}") for k, v in numbers.items() if v is not None and k != "guard"]
        out += [Text(f"  {text}") for text in guard_lines(numbers)]  # what the guard checked, one line each
        out += [Text(f"  {k}: {_fmt(v)}") for k, v in data.items() if k not in ("speak", "reason", "numbers")]
    for kind in DETAIL_KINDS:
        event = last.get(kind)
        if event is None:
            continue
        out.append(Text(line("inspector_section", kind=kind, turn=event.turn), style="bold cyan"))
        data = event.data
        if kind == "comprehension":
            ranked = sorted(data.get("hypotheses", []), key=lambda h: -float(h.get("p", 0.0)))
            out += [Text("  " + line("inspector_hypothesis", p=_fmt(float(h.get("p", 0.0))), label=h.get("label", h.get("h"))))
                    for h in ranked[:TOP_HYPOTHESES]]
            data = {k: v for k, v in data.items() if k != "hypotheses"}
        out += [Text(f"  {k}: {_fmt(v)}") for k, v in data.items()]
    plan = last.get("turn_plan")
    if plan is not None:  # the turn manager's account of the latest turn (who had the floor, who waited)
        out.append(Text(line("inspector_section", kind="turn manager", turn=plan.turn), style="bold cyan"))
        out += [Text(f"  {text}") for text in explain_plan(plan.data)]
    return out


class Inspector(VerticalScroll, can_focus=False):
    """The panel (hidden until toggled, scrolls when long); :meth:`update_from` redraws it."""

    def __init__(self, **kwargs: Any):
        super().__init__(**kwargs)
        self.rows: list[Text] = [Text(line("inspector_title"), style="bold")]

    def compose(self) -> ComposeResult:
        yield Static(self._text(), id="inspector-text")

    def _text(self) -> Text:
        return Text("\n").join(self.rows)

    def update_from(self, events: list[Event]) -> None:
        self.rows = inspector_lines(events)
        if self.is_mounted:
            self.query_one("#inspector-text", Static).update(self._text())

    @property
    def plain(self) -> str:
        return "\n".join(r.plain for r in self.rows)
