"""Issue 16, item 3: labels at 80x24 are shortened on purpose, never cut mid-word."""

from __future__ import annotations

from coachbot.registry import open_scenario
from coachbot.tui.app import CoachApp
from coachbot.tui.evacuation_view import crop_sign, render_evacuation
from coachbot.tui.tabletop_view import render_tabletop

SIZE = (80, 24)


def started(session):
    session.start()
    return session


async def test_the_status_bar_keeps_the_log_names_ends_at_80_columns(tmp_path):
    log = tmp_path / "tabletop-20261220T124322170883Z-seed0.mcap"
    app = CoachApp(open_scenario("evacuation", seed=0), log)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        shown = app.status.render().plain
        assert len(shown) <= app.status.size.width
        assert shown.endswith("seed0.mcap") and "…" in shown  # shortened in the middle, not cut at the end
        await pilot.press("ctrl+q")


def test_the_tabletop_tilt_line_is_shortened_not_cut():
    session = started(open_scenario("tabletop", seed=0))
    for width in (36, 30):
        text = render_tabletop(session.view(), max_width=width, max_height=22).plain
        tilt = next(row for row in text.split("\n") if row.startswith("tilt"))
        assert tilt.rstrip().endswith("°") or tilt.rstrip().endswith("°)"), tilt


def test_a_cropped_map_says_which_part_it_shows():
    session = started(open_scenario("evacuation:building40", seed=0))
    text = render_evacuation(session.view(), max_width=37, max_height=20).plain
    title = text.split("\n")[0]
    assert "rows " in title and "/40" in title and "↕" in title
    assert crop_sign(0, 10, 40, 0, 40, 40) == "rows 1-10/40 ↕"
