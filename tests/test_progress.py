"""Progress bars on stderr: drawn on a terminal, off for --json, --quiet and pipes."""

from __future__ import annotations

import io
import json
import subprocess
import sys

import pytest

from coachbot import progress
from coachbot.cli import main
from coachbot.pool import iterate, pool_map


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.fixture
def terminal(monkeypatch):
    """A make-believe terminal; ``terminal()`` makes it stderr (in the test body: pytest's capture
    replaces sys.stderr between fixture set-up and the test). Progress is reset afterwards."""
    err = _Terminal()

    def install() -> _Terminal:
        monkeypatch.setattr(sys, "stderr", err)
        return err

    yield install
    progress.configure(quiet=True)


def _double(x: int) -> int:
    return 2 * x


def test_a_bar_is_drawn_on_a_terminal(terminal):
    terminal = terminal()
    progress.configure(quiet=False)
    assert progress.enabled()
    assert pool_map(_double, range(4), 1, label="doubling things") == [0, 2, 4, 6]
    assert "doubling things" in terminal.getvalue()


def test_quiet_and_pipes_draw_nothing(terminal, monkeypatch):
    terminal = terminal()
    progress.configure(quiet=True)
    assert not progress.enabled()
    assert list(iterate(range(3), "counting")) == [0, 1, 2]
    assert terminal.getvalue() == ""
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    progress.configure(quiet=False)
    assert not progress.enabled()


def test_only_one_bar_at_a_time(terminal):
    terminal = terminal()
    progress.configure(quiet=False)
    with progress.task("outer", total=1) as outer:
        with progress.task("inner", total=1) as inner:
            inner(1)
        outer(1)
    assert "inner" not in terminal.getvalue()


@pytest.mark.parametrize("flag", ["--json", "--quiet"])
def test_json_and_quiet_turn_the_bar_off(terminal, capsys, flag):
    terminal = terminal()
    assert main(["bench", "mdp", "--quick", flag]) == 0
    assert "bench mdp" not in terminal.getvalue()
    if flag == "--json":
        json.loads(capsys.readouterr().out)


def test_without_flags_a_terminal_gets_the_bar(terminal, capsys):
    terminal = terminal()
    assert main(["bench", "mdp", "--quick"]) == 0
    assert "bench mdp" in terminal.getvalue()


def test_progress_is_imported_lazily():
    code = ("import sys; import coachbot.pool, coachbot.progress; "
            "print(sorted(m for m in sys.modules if m.startswith('rich')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
