"""The F1 help screen: what can be asked in the current scenario, as a modal over the app.

Every line comes from ``dialogues/tui.toml``: the shared intents, the contrastive and policy
questions, the scenario's move grammar (picked from its
:class:`~coachbot.dialogue.vocabulary.Vocabulary`), the names the coach can ground, and the keys.
"""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Static

from coachbot.tui.lines import line, tui_templates

#: How many grounded names the help lists at most (a big building has dozens of regions).
MAX_NAMES = 16


def scenario_vocabulary(session: Any) -> Any | None:
    """The session's vocabulary (None if it cannot be built: the help then omits the names)."""
    from coachbot.dialogue.vocabulary import vocabulary_for  # noqa: PLC0415

    domain = getattr(session, "domain", None) or getattr(session, "building", None)
    try:
        return vocabulary_for(getattr(session, "scenario", ""), domain)
    except Exception:  # noqa: BLE001  (help must open whatever the domain object looks like)
        return None


def help_lines(session: Any, keys: dict[str, str]) -> list[str]:
    """The help text for ``session``, one paragraph per item.

    Args:
        session: The running session (its ``scenario`` and domain pick the move grammar).
        keys: Display names of the app's keys: ``inspector``, ``theme``, ``palette``, ``help``.

    Example:
        >>> from coachbot.registry import open_scenario
        >>> keys = {"inspector": "f2", "theme": "f3", "palette": "ctrl+p", "help": "f1"}
        >>> "up, down" in " ".join(help_lines(open_scenario("two-rewards", seed=0), keys))
        True
    """
    vocab = scenario_vocabulary(session)
    grammar = "none"
    if vocab is not None:
        grammar = vocab.moves or ("explain" if vocab.free_text == "explain" else "none")
    scenario = getattr(session, "scenario", "?")
    questions = f"help_questions_{scenario}"  # a scenario's own questions, where it lists them
    out = [line("help_title", scenario=scenario), line("help_shared"),
           line(questions if tui_templates().has(questions) else "help_questions"), line(f"help_moves_{grammar}")]
    if vocab is not None:
        names = sorted({e.phrases[0] if e.phrases else e.id for e in vocab.entities if e.kind != "direction"})
        if names:
            shown = names[:MAX_NAMES] + (["..."] if len(names) > MAX_NAMES else [])
            out.append(line("help_names", names=", ".join(shown)))
    out += [line("help_keys", **keys), line("help_close")]
    return out


class HelpScreen(ModalScreen[None]):
    """Modal help; Escape (or F1, or q) closes it."""

    BINDINGS = [Binding("escape,f1,q", "dismiss", line("help_close"), show=False)]

    def __init__(self, paragraphs: list[str], **kwargs: Any):
        super().__init__(**kwargs)
        self.paragraphs = paragraphs

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="help-box"):
            yield Static(Text(self.paragraphs[0], style="bold"), id="help-title")
            for _i, text in enumerate(self.paragraphs[1:]):
                yield Static(Text(text), classes="help-item")

    async def action_dismiss(self, result: None = None) -> None:
        self.dismiss(result)
