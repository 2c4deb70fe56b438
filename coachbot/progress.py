"""Progress on long work (``study``, ``bench``, ``eval``): a ``rich.progress`` bar on stderr.

Shown only when stderr is a terminal and the command was not given ``--quiet`` or ``--json``
(the CLI calls :func:`configure`); otherwise every function here does nothing. ``rich.progress``
is imported only when a bar is actually drawn, so importing this module costs nothing.

Work reports through :func:`task`::

    with task("study rare", total=len(games)) as advance:
        for game in games:
            play(game)
            advance()

Only one bar is live at a time: a task opened inside another one (a study's pool inside a
benchmark) advances nothing and draws nothing.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager

_enabled = False
_active = False


def configure(*, quiet: bool) -> None:
    """Turn bars on for this process when stderr is a terminal and ``quiet`` is false."""
    global _enabled
    try:
        tty = sys.stderr.isatty()
    except (AttributeError, ValueError):
        tty = False
    _enabled = tty and not quiet


def enabled() -> bool:
    return _enabled


def _nothing(steps: int = 1) -> None:
    return None


@contextmanager
def task(label: str, total: int | None = None) -> Iterator[Callable[[int], None]]:
    """A bar for ``total`` steps (a spinner with the elapsed time when ``total`` is None); yields ``advance``."""
    global _active
    if not _enabled or _active:
        yield _nothing
        return
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, SpinnerColumn, TextColumn,
                               TimeElapsedColumn, TimeRemainingColumn)

    columns = [SpinnerColumn(), TextColumn("{task.description}")]
    if total is not None:
        columns += [BarColumn(), MofNCompleteColumn(), TextColumn("eta"), TimeRemainingColumn()]
    columns += [TimeElapsedColumn()]
    _active = True
    try:
        with Progress(*columns, console=Console(stderr=True), transient=True) as bar:
            tid = bar.add_task(label, total=total)
            yield lambda steps=1: bar.advance(tid, steps)
    finally:
        _active = False
