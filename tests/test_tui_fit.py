"""Labels at 80x24 are shortened on purpose, never cut mid-word."""

from __future__ import annotations

import pytest

from coachbot.registry import SCENARIOS, open_scenario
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


# --------------------------------------------------------------------------- no known label cut, any scenario
def known_labels(session) -> set[str]:
    """The fixed labels a world view draws: the dialogue files' ``view_*`` / ``tui_*`` phrases
    without slots, and the domain's own names (its title, floors, colours)."""
    labels = {text for key, variants in session.templates.variants.items() if key.startswith(("view_", "tui_"))
              for text in variants if "{" not in text}
    d = getattr(session, "domain", None)
    labels.add(str(getattr(d, "name", "")))
    labels.update(str(f) for f in getattr(d, "floors", ()))
    labels.update(str(getattr(c, "name", c)) for c in getattr(d, "colours", ()))
    return {x for x in labels if len(x) >= 4}


def cut_labels(rows: list[str], labels: set[str]) -> list[tuple[str, str]]:
    """(row, label) for each row that ends inside a word of a known label ("third floo").

    Example:
        >>> cut_labels(["first floor  third floo", "third floor", "third"], {"third floor"})
        [('first floor  third floo', 'third floor')]
    """
    out = []
    for row in rows:
        end = row.rstrip()
        for label in labels:
            for k in range(4, len(label)):
                if label[k - 1].isalnum() and label[k].isalnum() and end.endswith(label[:k]):
                    out.append((row, label))
                    break
    return out


def test_the_cut_check_finds_the_issues_cut_labels():
    assert cut_labels(["first floor  second floor third floo"], {"third floor"})  # the fire-rescue header
    assert cut_labels(["▶ the napkin   reaching f"], {"reaching for"})  # the cleaning status column
    assert not cut_labels(["first floor  second floor third", "reaching …"], {"third floor", "reaching for"})


@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
async def test_no_known_label_is_cut_at_80x24(tmp_path, scenario):
    app = CoachApp(open_scenario(scenario, seed=0), tmp_path / "t.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        labels = known_labels(app.session)
        for _ in range(3):
            world = app.world
            rows = world.render().plain.split("\n")
            assert all(len(r) <= world.size.width for r in rows)
            assert not cut_labels(rows, labels)
            await pilot.press("n")
        await pilot.press("ctrl+q")
