"""The RARE world views: board, staged block, robot's blocks and the belief panel, in the TUI."""

import re

from coachbot.registry import open_scenario
from coachbot.session.turns import UserTurn
from coachbot.tui.app import CoachApp
from coachbot.tui.rare_view import SudokuWorldView, TwoRewardsWorldView, compact_label, render_grid, render_sudoku
from coachbot.tui.world import world_view_class


def test_world_views_are_registered():
    assert world_view_class("sudoku") is SudokuWorldView
    assert world_view_class("two-rewards") is TwoRewardsWorldView


def test_render_fits_any_size_and_shows_the_belief():
    s = open_scenario("sudoku", seed=0)
    s.start()
    for _ in range(5):
        s.step(UserTurn.tick())
    for w, h in [(60, 30), (40, 20), (20, 8), (1, 1)]:
        text = render_sudoku(s.view(), max_width=w, max_height=h)
        rows = text.plain.split("\n")
        assert len(rows) <= h and all(len(r) <= w for r in rows)
    plain = render_sudoku(s.view(), max_width=60, max_height=30).plain
    assert "My guesses after" in plain and "known:" in plain and "robot" in plain
    g = open_scenario("two-rewards:pit", seed=0)
    g.start()
    g.step(UserTurn.tick())
    for w, h in [(60, 30), (30, 12), (5, 3)]:
        rows = render_grid(g.view(), max_width=w, max_height=h).plain.split("\n")
        assert len(rows) <= h and all(len(r) <= w for r in rows)
    assert "?" in render_grid(g.view(), max_width=60, max_height=30).plain  # the imagined pit


async def test_play_sudoku_with_keys(tmp_path):
    app = CoachApp(open_scenario("sudoku", seed=0), tmp_path / "t.mcap")
    async with app.run_test(size=(110, 36)) as pilot:
        await pilot.pause()
        assert isinstance(app.focused, SudokuWorldView)
        await pilot.press("1")  # stage red: next to the pre-placed red, so the coach warns
        await pilot.pause()
        board = app.world.render().plain
        assert "Staged: red" in board and "the coach warned" in board
        said = [e.data for e in app.runner.events if e.kind == "coach_utterance"]
        assert said[-1]["template"].startswith("warn_row")
        chat = " ".join(" ".join(s.text for s in app.chat.lines).split())
        assert " ".join(said[-1]["text"].split()) in chat
        await pilot.press("r")  # return it
        await pilot.press("3")  # stage yellow
        await pilot.press("p")  # place it
        await pilot.pause()
        assert app.session.game.human_placed == 1
        assert "My guesses after 2 moves" in app.world.render().plain


async def test_watch_two_rewards(tmp_path):
    app = CoachApp(open_scenario("two-rewards", seed=1), tmp_path / "t.mcap")
    async with app.run_test(size=(110, 36)) as pilot:
        await pilot.pause()
        for _ in range(3):
            await pilot.press("n")
        await pilot.pause()
        plain = app.world.render().plain
        assert "@" in plain and "+100" in plain and "My guesses after 3 moves" in plain
        await pilot.press("left")
        await pilot.pause()
        assert app.session.mode == "play"


def test_at_80_columns_labels_wrap_or_end_in_an_ellipsis_instead_of_being_cut():
    # An 80x24 terminal gives the world view about 37 columns and 19 rows.
    s = open_scenario("sudoku", seed=0)
    s.start()
    s.step(UserTurn.say("stage red"))  # warned: the staged line is at its longest
    plain = render_sudoku(s.view(), max_width=37, max_height=19).plain
    flat = " ".join(plain.split())
    assert "1-6 stage ROYGBP · p place · r return" in flat and "(the coach warned)" in flat
    full = {compact_label(h) for h in s.view().belief["hypotheses"]}
    rows = plain.split("\n")
    title = next(i for i, r in enumerate(rows) if r.startswith("My guesses"))
    hyp_rows = [r for r in rows[title + 1:] if not r.startswith("known:")]  # the labelled bars
    shown = [re.sub(r"\s+\d\.\d\d$", "", r.split("█")[0].rstrip()) for r in hyp_rows]
    assert shown and all(x in full or (x.endswith("…") and any(f.startswith(x[:-1]) for f in full)) for x in shown)
    g = open_scenario("two-rewards", seed=0)
    g.start()
    grid = render_grid(g.view(), max_width=37, max_height=19).plain.split("\n")
    top = next(i for i, r in enumerate(grid) if "+10" in r and "+100" in r)  # below the (wrapped) title
    assert grid[top + 1].count(".") == 7  # empty floor is drawn, so the grid's edge shows


async def test_two_rewards_play_mode_prompts_once_per_wait(tmp_path):
    # Ticks while you think (n here; autoplay sends the same turns): "it's your move" once.
    app = CoachApp(open_scenario("two-rewards", seed=1), tmp_path / "t.mcap")
    async with app.run_test(size=(110, 36)) as pilot:
        await pilot.pause()
        await pilot.press("up")
        for _ in range(4):
            await pilot.press("n")
        await pilot.pause()
        said = [e.data["template"] for e in app.runner.events if e.kind == "coach_utterance"]
        assert app.session.mode == "play" and sum(t.startswith("grid_your_move") for t in said) == 1


def test_control_conditions_hide_the_belief_panel():
    for scenario, render in (("sudoku", render_sudoku), ("two-rewards", render_grid)):
        for condition in ("none", "control", "justification"):
            s = open_scenario(scenario, seed=0, condition=condition)
            s.start()
            plain = render(s.view(), max_width=60, max_height=30).plain
            hidden = condition != "justification"
            assert ("known:" not in plain and "hidden" in plain) == hidden, (scenario, condition)


def test_control_conditions_do_not_draw_the_warned_route():
    from coachbot.session.turns import UserTurn

    for condition, drawn in (("control", False), ("justification", True)):
        g = open_scenario("two-rewards", seed=0, condition=condition)
        g.start()
        for _ in range(30):  # watch until the coach warns (a route is pending)
            g.step(UserTurn.tick())
            if g.view()["route"]:
                break
        assert g.view()["route"], condition
        rows = g.view()["passable"].shape[0]
        grid = render_grid(g.view(), max_width=60, max_height=30).plain.split("\n")[1:1 + rows]  # the map only
        assert any("·" in row for row in grid) == drawn, condition
