"""Snapshot tests of the TUI at 80x24 and 160x48 (pytest-textual-snapshot; refresh with ``--snapshot-update``).

Deterministic by construction: seed 0, a fixed log file name (the status bar shows it), no clock
in view, and the world view focused (no blinking input cursor).
"""

from __future__ import annotations

import pytest

from coachbot.registry import open_scenario
from coachbot.tui.app import APP_KEYS, CoachApp

pytest.importorskip("pytest_textual_snapshot")
SIZE = (80, 24)


def evacuation_app(tmp_path) -> CoachApp:
    return CoachApp(open_scenario("evacuation", seed=0), tmp_path / "snap.mcap", keymap={})


def test_evacuation_80x24(snap_compare, tmp_path):
    assert snap_compare(evacuation_app(tmp_path), press=["n", "n"], terminal_size=SIZE)


def test_help_screen(snap_compare, tmp_path):
    assert snap_compare(evacuation_app(tmp_path), press=[APP_KEYS["help"]], terminal_size=SIZE)


def test_inspector_open(snap_compare, tmp_path):
    assert snap_compare(evacuation_app(tmp_path), press=["n", APP_KEYS["inspector"]], terminal_size=SIZE)


def test_evacuation_160x48(snap_compare, tmp_path):
    """A large screen: the map drawn zoomed (4x2 per cell), the chat wrapped to its wider pane."""
    assert snap_compare(evacuation_app(tmp_path), press=["n", "n"], terminal_size=(160, 48))


#: Every scenario's main screen at 80x24 after two steps (evacuation is above). Tabletop opens on its
#: default task; the search games on their default field; sudoku watches the simulated player.
MAIN_SCREENS = ["cleaning", "fire-rescue", "minesweeper", "navigation", "sudoku", "tabletop", "treasure",
                "two-rewards"]


@pytest.mark.parametrize("scenario", MAIN_SCREENS)
def test_main_screen_80x24(snap_compare, tmp_path, scenario):
    app = CoachApp(open_scenario(scenario, seed=0), tmp_path / "snap.mcap", keymap={})
    assert snap_compare(app, press=["n", "n"], terminal_size=SIZE)
