"""The scenario picker of ``coachbot play --pick``: a list of every playable target, from the registry.

Each scenario of :data:`coachbot.registry.SCENARIOS` is listed by its id and title (its default
domain), followed by its other domain files as ``id:name``. Enter returns the chosen target (what
``coachbot play`` takes), Escape or q returns None.
"""

from __future__ import annotations

from typing import Any

from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.widgets import Footer, OptionList, Static
from textual.widgets.option_list import Option

from coachbot.tui.lines import line


def picker_targets() -> list[tuple[str, str]]:
    """``(target, label)`` for every scenario and each of its non-default domain files, registry order.

    Example:
        >>> picker_targets()[0][0]
        'evacuation'
    """
    from coachbot.registry import SCENARIOS  # noqa: PLC0415

    out = []
    for sid, scenario in SCENARIOS.items():
        out.append((sid, line("picker_option", target=sid, title=scenario.title)))
        for name, path in scenario.domain_files().items():
            if name != scenario.default_domain:
                target = f"{sid}:{name}"
                about = domain_about(path)
                out.append((target, line("picker_domain_about", target=target, about=about) if about
                            else line("picker_domain", target=target, scenario=sid)))
    return out


def domain_about(path) -> str:
    """What a domain file says it is: its ``[scenario]`` name and description ("" if it has none)."""
    import tomllib  # noqa: PLC0415

    try:
        head = tomllib.loads(path.read_text(encoding="utf-8")).get("scenario", {})
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return ""
    name, description = str(head.get("name", "")).strip(), str(head.get("description", "")).strip()
    return f"{name}: {description}" if name and description else name or description


class PickerApp(App[str | None]):
    """A list of targets; the app's result is the chosen one (None when left with Escape)."""

    TITLE = "coachbot"
    ENABLE_COMMAND_PALETTE = False
    BINDINGS = [Binding("escape,q", "leave", line("key_quit"))]
    CSS = "#picker-title { padding: 0 1; text-style: bold; } #targets { height: 1fr; }"

    def __init__(self, **kwargs: Any):
        super().__init__(**kwargs)
        self.targets = picker_targets()

    def compose(self) -> ComposeResult:
        yield Static(line("picker_title"), id="picker-title")
        yield OptionList(*(Option(label, id=target) for target, label in self.targets), id="targets")
        yield Footer(show_command_palette=False)

    def on_mount(self) -> None:
        self.query_one("#targets", OptionList).focus()

    def on_option_list_option_selected(self, message: OptionList.OptionSelected) -> None:
        self.exit(message.option.id)

    def action_leave(self) -> None:
        self.exit(None)


def pick_scenario() -> str | None:
    """Run the picker in the terminal; the chosen target, or None."""
    return PickerApp().run()
