"""SPEAR's study scenarios (thesis 3.2.6, 3.2.9): navigation, fire rescue, cleaning.

Covers: the domain formats and their errors, SPEAR's positive mode and retrained rollouts, the cover
each scenario's update gets, C1/C2/C3 over- and understatement, the return with and without the
update, the sessions (determinism, intents, logs that replay identically) and their world views.
"""

from __future__ import annotations

import numpy as np
import pytest

from coachbot.scenarios.reward_tasks.coach import decide
from coachbot.dialogue.templates import load_templates
from coachbot.errors import CoachbotError, DomainError
from coachbot.explain.spear import spear
from coachbot.registry import SCENARIOS, create_session, load_domain, open_scenario
from coachbot.session.runner import SessionRunner
from coachbot.session.replay import replay_log
from coachbot.session.turns import UserTurn
from coachbot.sim.cleaning import CleaningWorld, cleaning_predicates, load_cleaning, parse_cleaning
from coachbot.sim.fire_rescue import fire_rescue_predicates, fire_rescue_world, parse_fire_rescue
from coachbot.sim.navigation import navigation_predicates, navigation_world, parse_navigation
from coachbot.sim.reward_belief import RewardBelief

SCENARIO_IDS = ("navigation", "fire-rescue", "cleaning")
TARGETS = ("navigation", "navigation:blue_cells", "fire-rescue", "cleaning", "cleaning:cereals")


def domain_of(target: str):
    sid, _, name = target.partition(":")
    scenario = SCENARIOS[sid]
    path = scenario.domain_files()[name] if name else scenario.default_path()
    return scenario, load_domain(scenario, path.read_text(encoding="utf-8"), str(path))


def play(target: str, *, seed: int = 0, condition: str | None = None, says=()):
    session = open_scenario(target, seed=seed, condition=condition)
    events = session.start()
    for text in says:
        events += session.step(UserTurn.say(text))
    while not session.finished:
        events += session.step(UserTurn.tick())
    return session, events


def spoken(events):
    return [e for e in events if e.kind == "decision" and e.data["speak"]]


def updates(events):
    return [e.data["text"] for e in events if e.kind == "coach_utterance" and e.data.get("highlight")]


def episode_return(events) -> float:
    return next(e.data["return"] for e in events if e.kind == "episode_end")


TINY_NAV = '''
[scenario]
id = "navigation"
name = "Tiny"
[map]
terrain = """
#########
#S.....G#
#.bb....#
#########
"""
[colours.b]
name = "blue"
reward = 100.0
ends = true
[dynamics]
gamma = 0.99
[coach]
threshold = -3.0
updates = ["positive"]
'''


# --------------------------------------------------------------------------- domain files
@pytest.mark.parametrize("sid", SCENARIO_IDS)
def test_every_domain_file_loads_and_the_default_documents_its_format(sid):
    scenario = SCENARIOS[sid]
    assert scenario.conditions == ("coach", "baseline", "exact", "raw", "silent")
    files = scenario.domain_files()
    assert files and scenario.default_domain in files
    assert "FORMAT" in scenario.default_path().read_text().split("[scenario]")[0]
    for path in files.values():
        load_domain(scenario, path.read_text(encoding="utf-8"), str(path))


NAV_BAD = [
    (TINY_NAV.replace("reward = 100.0", "rewrd = 100.0"), "colours.b.rewrd", 14, "did you mean 'reward'"),
    (TINY_NAV.replace("#.bb....#", "#.bbX...#"), "map.terrain", 9, "unknown map character 'X'"),
    (TINY_NAV.replace("#S.....G#", "#......G#"), "map.terrain", None, "exactly one 'S'"),
    (TINY_NAV.replace("#.bb....#", "##bb....#").replace("#S.....G#", "#S#....G#")
     .replace("ends = true", "ends = false"), "map.terrain", None, "no goal can be reached"),
    (TINY_NAV.replace('updates = ["positive"]', 'updates = ["sideways"]'), "coach.updates", None, "coach.updates"),
    (TINY_NAV.replace("gamma = 0.99", "gamma = 1.0"), "dynamics.gamma", None, "(0, 1)"),
    (TINY_NAV.replace("threshold = -3.0", ""), "coach.threshold", None, "missing key 'threshold'"),
    (TINY_NAV + "\n[extra]\nx = 1\n", "extra", None, "unknown table [extra]"),
    ("[scenario\nid = 1", None, 1, "not valid TOML"),
]


@pytest.mark.parametrize("text,key,line,words", NAV_BAD)
def test_navigation_errors_name_the_file_line_and_key(text, key, line, words):
    with pytest.raises(DomainError) as err:
        parse_navigation(text, "bad.toml")
    e = err.value
    assert e.path == "bad.toml" and e.key == key and words in str(e)
    if line is not None:
        assert e.line == line
    else:
        assert e.line is not None or key is None


def _fire_text() -> str:
    return SCENARIOS["fire-rescue"].default_path().read_text()


def _cleaning_text() -> str:
    return SCENARIOS["cleaning"].default_path().read_text()


@pytest.mark.parametrize("edit,key,words", [
    (lambda t: t.replace('"the third floor"]', '"the third floor", "the roof"]'), "floors.names", "has 3 floor(s)"),
    (lambda t: t.replace('victims = ["kitchen@2"]', 'victims = ["kitchen@7"]'), "people.victims", "kitchen@7"),
    (lambda t: t.replace('victims = ["kitchen@2"]', 'victims = ["attic@2"]'), "people.victims", "attic@2"),
    (lambda t: t.replace("[rooms.n]", "[rooms.q]"), "map.rooms", "no [rooms.n] table"),
    (lambda t: t.replace('kind = "stairs"', 'kind = "ladder"', 1), "rooms.n.kind", "must be one of"),
])
def test_fire_rescue_errors_name_the_key(edit, key, words):
    with pytest.raises(DomainError) as err:
        parse_fire_rescue(edit(_fire_text()), "fire.toml")
    assert err.value.key == key and words in str(err.value) and err.value.line is not None


@pytest.mark.parametrize("edit,key,words", [
    (lambda t: t.replace('type = "cup"', 'type = "bowl"'), "object.type", "type 'bowl' has no [types.bowl]"),
    (lambda t: t.replace('id = "mug"\nphrase = "the mug"\ntype = "cup"\ncolour = "white"\ntrash = false',
                         'id = "mug"\nphrase = "the mug"\ntype = "cup"\ncolour = "white"\ntrash = false\nvalue = 5.0'),
     "object.value", "< 0 otherwise"),
    (lambda t: t.replace('phrase = "the mug"', 'phrase = "the mug"\nheight = 3'), "object.height", "unknown key"),
    (lambda t: t.replace('id = "mug"', 'id = "napkin"'), "object", "two objects share the id 'napkin'"),
    (lambda t: t.replace("threshold = -15.0", "threshold = \"low\""), "coach.threshold", "finite number"),
])
def test_cleaning_errors_name_the_key(edit, key, words):
    with pytest.raises(DomainError) as err:
        parse_cleaning(edit(_cleaning_text()), "table.toml")
    assert err.value.key == key and words in str(err.value) and err.value.line is not None


def test_cleaning_object_errors_point_at_the_objects_header():
    text = _cleaning_text().replace('type = "cup"', 'type = "bowl"')
    with pytest.raises(DomainError) as err:
        parse_cleaning(text, "table.toml")
    assert text.splitlines()[err.value.line - 1].strip() == "[[object]]"
    assert "object 7" in str(err.value)


# --------------------------------------------------------------------------- SPEAR extensions
def test_positive_spear_on_a_tiny_grid_covers_the_good_cells_and_nothing_else():
    d = parse_navigation(TINY_NAV, "tiny.toml")
    world = navigation_world(d)
    preds = navigation_predicates(d, world, load_templates("spear", "navigation"))
    start = world.state(d.start)
    # The agent's plan goes east to G: -1 a step, so the running reward reaches -3 after 3 steps.
    result = spear(world, RewardBelief(), start, preds, preds.costs, threshold=-3.0, sign=1)
    # pi* goes down to the blue cells (2 steps for +100) instead of 6 steps to G.
    assert world.cells(result.desired) == [(1, 1), (2, 1), (2, 2)]
    assert world.cells(result.targets) == [(2, 2)]
    assert result.case == 1 and result.cover.overlap == 0
    assert [preds.predicates[j].id for j in result.cover.selected] == ["colour:blue"]
    assert sorted(world.cells(result.claimed)) == [(2, 2), (2, 3)]
    # Nothing to say when the plan never falls to R_L.
    assert spear(world, RewardBelief(), start, preds, preds.costs, threshold=-10.0, sign=1).case == 0


def test_spear_sign_must_be_minus_or_plus_one():
    d = parse_navigation(TINY_NAV, "tiny.toml")
    world = navigation_world(d)
    with pytest.raises(ValueError, match="sign"):
        spear(world, RewardBelief(), 0, np.ones((world.mdp.n_states, 1), bool), np.ones(1), threshold=0.0, sign=0)


def test_retrained_rollouts_name_every_red_cell_on_the_way():
    _, d = domain_of("navigation")
    world = navigation_world(d)
    preds = navigation_predicates(d, world, load_templates("spear", "navigation"))
    start = world.state(d.start)
    one = spear(world, RewardBelief(), start, preds, preds.costs, threshold=-20.0, k=10)
    every = spear(world, RewardBelief(), start, preds, preds.costs, threshold=-20.0, k=10, retrain=True)
    assert len(one.targets) == 1  # without retraining, k deterministic rollouts are all the same
    assert len(every.targets) > 1 and set(one.targets) < set(every.targets)
    assert all(world.is_bad(s) for s in every.targets)
    assert [preds.predicates[j].id for j in every.cover.selected] == ["colour:red"]
    # The single-crossing cover leaves the agent walking into red cells it wasn't told about.
    plan = lambda r: world.rollout_in_truth(RewardBelief().told_bad(r.claimed), start).total  # noqa: E731
    assert plan(every) == 77 > plan(one)


# --------------------------------------------------------------------------- the covers
def first_update(target: str, condition: str = "coach"):
    _, events = play(target, condition=condition)
    return spoken(events), updates(events), events


def test_navigation_negative_update_keeps_off_the_red_cells():
    decisions, said, _ = first_update("navigation")
    d = decisions[0].data
    assert d["sign"] == "negative" and d["update"]["dnf"] == "the red cells" and d["numbers"]["case"] == 1
    assert said[0] in ("Keep off the red cells.", "Stay off the red cells: there's a bad reward there.")
    assert first_update("navigation", "baseline")[1][0] == "There's a bad reward in the red cells."


def test_navigation_positive_update_names_the_good_colour():
    decisions, said, events = first_update("navigation:blue_cells")
    d = decisions[0].data
    assert d["sign"] == "positive" and d["update"]["dnf"] == "the blue cells" and d["numbers"]["overlap"] == 0
    assert said[0] in ("Head for the blue cells.", "Make for the blue cells: there's a good reward there.")
    _, domain = domain_of("navigation:blue_cells")
    blue = next(c for c in domain.colours if c.name == "blue")
    highlight = next(e.data["highlight"] for e in events if e.kind == "coach_utterance" and e.data.get("highlight"))
    assert {tuple(c) for c in highlight} <= set(blue.cells)  # a positive update claims only good cells
    assert first_update("navigation:blue_cells", "baseline")[1][0] == "There's a good reward in the blue cells."


def test_fire_rescue_tells_where_the_victims_are_then_where_the_fire_is():
    decisions, said, events = first_update("fire-rescue")
    assert [d.data["sign"] for d in decisions] == ["positive", "negative"]
    assert decisions[0].data["update"]["dnf"] == "the kitchen on the second floor"
    assert decisions[1].data["update"]["dnf"] == "the north stairs"  # relaxed: both flights, one burns
    assert decisions[1].data["numbers"]["overstatement"] > 0
    assert "victims in the kitchen on the second floor" in said[0] or "in the kitchen on the second floor" in said[0]
    assert next(e for e in events if e.kind == "episode_end").data["outcome"] == "rescued"
    exact = first_update("fire-rescue", "exact")[0]
    assert exact[1].data["update"]["dnf"] == "the north stairs up to the second floor"
    # S-bar is the first burning cell; the flight's other three burn too (don't-cares, so still exact).
    assert exact[1].data["numbers"]["overstatement"] == 3


def test_cleaning_update_names_the_energy_drink():
    decisions, said, _ = first_update("cleaning")
    assert "energy drink" in decisions[0].data["update"]["dnf"]
    assert said[0] in ("Don't throw away the energy drinks.",
                       "Stop: don't throw away the energy drinks, they aren't trash.")
    baseline = first_update("cleaning", "baseline")[1]
    assert baseline[0] == "There's a bad reward when the energy drinks are in the trash."
    assert baseline[1] == "There's a bad reward when the mug is in the trash."


@pytest.mark.parametrize("condition,style,words,over,under", [
    ("coach", "C3", "the cereals", 1, 0),
    ("exact", "C2", "the red cereal or the purple cereal", 0, 0),
    ("raw", "C1", "obj_2 and obj_4", 0, 0),
])
def test_cleaning_update_styles_read_like_fig_3_8(condition, style, words, over, under):
    decisions, said, _ = first_update("cleaning:cereals", condition)
    n = decisions[0].data["numbers"]
    assert n["style"] == style and n["targets"] == 2
    assert (n["overstatement"], n["understatement"]) == (over, under)
    assert words in said[0]


def test_cleaning_relaxed_cover_overstates_into_the_box_already_in_the_trash():
    domain = load_cleaning(SCENARIOS["cleaning"].domain_files()["cereals"])
    world = CleaningWorld(domain)
    preds, things = cleaning_predicates(domain, load_templates("spear", "cleaning"))
    d = decide(world, preds, RewardBelief(), domain.start, threshold=-30.0, k=5, retrain=True)
    assert [world.pair(s) for s in d.targets] == [(1, 2), (3, 2)]  # the red and purple cereals in the trash
    assert sorted(world.pair(s) for s in d.claimed) == [(0, 2), (1, 2), (3, 2)]  # + the yellow one, already in
    assert [things[j].phrase for j in d.update.predicates] == ["the cereals"]


def test_fire_rescue_update_styles_score_over_and_understatement():
    _, domain = domain_of("fire-rescue")
    world = fire_rescue_world(domain)
    preds = fire_rescue_predicates(domain, world, load_templates("spear", "fire-rescue"))
    start = world.state(domain.start)
    told = RewardBelief().told_good(world.state(c) for c in domain.room_cells("kitchen", 2))
    scores = {}
    for style in ("C1", "C2", "C3"):
        d = decide(world, preds, told, start, threshold=-25.0, style=style, coords=world.grid.cells)
        assert d.sign == -1 and d.targets == (world.state((2, 10)),)
        scores[style] = (d.update.overstatement, d.update.understatement)
    assert scores["C1"] == (0, 0)
    assert scores["C2"] == (3, 0)  # the flight's other burning cells: don't-cares, fire all the same
    assert scores["C3"][0] > scores["C2"][0] and scores["C3"][1] == 0


# --------------------------------------------------------------------------- before and after
@pytest.mark.parametrize("target", TARGETS)
def test_the_agent_does_better_after_the_update(target):
    _, coached = play(target)
    _, silent = play(target, condition="silent")
    assert episode_return(coached) > episode_return(silent)
    first = spoken(coached)[0].data["numbers"]
    assert first["plan_return"] < first["best_return"]
    assert not spoken(silent) and any(e.data["reason"] == "condition_silent" for e in silent if e.kind == "decision")


def test_stochastic_navigation_samples_rollouts_and_is_deterministic_per_seed():
    scenario, domain = domain_of("navigation")
    text = domain.source.replace("slip = 0.0", "slip = 0.15")
    stochastic = load_domain(scenario, text, "<slippery>")

    def run(seed):
        s = create_session(scenario, stochastic, seed=seed)
        events = s.start()
        while not s.finished:
            events += s.step(UserTurn.tick())
        return events

    a, b = run(5), run(5)
    assert [e.to_json() for e in a] == [e.to_json() for e in b]
    assert [e.to_json() for e in a] != [e.to_json() for e in run(6)]
    assert len(spoken(a)[0].data["numbers"]["rollout_returns"]) == domain.coach.rollouts


# --------------------------------------------------------------------------- sessions
@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("condition", ["coach", "raw", "silent"])
def test_session_logs_replay_identically(tmp_path, target, condition):
    session = open_scenario(target, seed=2, condition=condition)
    log = tmp_path / "s.mcap"
    with SessionRunner(session, log) as runner:
        runner.start()
        runner.step(UserTurn.say("why?"))
        while not runner.finished:
            runner.step(UserTurn.tick())
        runner.step(UserTurn.say("where are you?"))
        runner.step(UserTurn.say("quit"))
    report = replay_log(log)
    assert report.identical, report.first_difference
    assert report.user_turns > 2


@pytest.mark.parametrize("target", TARGETS)
def test_same_seed_same_events_byte_for_byte(target):
    _, a = play(target, seed=4, says=("why?", "help"))
    _, b = play(target, seed=4, says=("why?", "help"))
    assert [e.to_json() for e in a] == [e.to_json() for e in b]


@pytest.mark.parametrize("target", TARGETS)
def test_why_is_answered_from_the_recorded_numbers(target):
    # Plain by default: "why?" gives the reason without figures; "how do you know?"
    # gives the figures of the logged decision.
    session, events = play(target, says=("why?", "how do you know?"))
    said = [e.data for e in events if e.kind == "coach_utterance"]
    why = next(d for d in said if d.get("intent") == "why")
    details = next(d for d in said if d.get("intent") == "details")
    n = spoken(events)[0].data["numbers"]
    assert "threshold" not in why["text"] and f"{n['threshold']:g}" not in why["text"]
    assert details["template"].startswith("details.")
    assert f"{n['after_return']:g}" in details["text"] and f"{n['best_return']:g}" in details["text"]
    assert f"my threshold of {n['threshold']:g}" in details["text"]


def test_shared_intents_and_nonsense():
    session = open_scenario("cleaning", seed=0)
    session.start()
    said = lambda text: [e for e in session.step(UserTurn.say(text)) if e.kind == "coach_utterance"]  # noqa: E731
    last = session.last_line
    repeat = said("repeat")[0].data
    assert repeat["template"].startswith("repeat.") and repeat["text"].endswith(last)
    assert said("help")[0].data["template"].startswith("help")
    assert said("purple monkey dishwasher")[0].data["intent"] == "unknown"
    assert said("yes")[0].data["template"].startswith("yes_no_nothing")
    assert "reaching for the chip bag" in said("where are you?")[0].data["text"]
    assert not session.finished
    events = session.step(UserTurn.say("quit"))
    assert any(e.kind == "episode_end" and e.data["outcome"] == "quit" for e in events)
    assert session.finished
    assert said("why?")[0].data["intent"] == "why"  # still answers after the end
    over = [e for e in session.step(UserTurn.tick()) if e.kind == "coach_utterance"]
    assert over[0].data["template"].startswith("session_over")


def test_why_when_the_plan_is_fine_says_so():
    scenario = SCENARIOS["navigation"]
    domain = load_domain(scenario, TINY_NAV.replace("threshold = -3.0", "threshold = -50.0"), "<tiny>")
    session = create_session(scenario, domain, seed=0)
    events = session.start()
    assert not spoken(events)
    why = [e for e in session.step(UserTurn.say("why?")) if e.kind == "coach_utterance"][0]
    assert why.data["template"].startswith("why_quiet") and "threshold" not in why.data["text"]
    assert "94" not in why.data["text"]
    details = [e for e in session.step(UserTurn.say("details")) if e.kind == "coach_utterance"][0]
    assert details.data["intent"] == "details" and "94" in details.data["text"]


def test_silent_why_only_says_it_is_observing_and_the_log_keeps_the_withheld_update():
    _, events = play("navigation", condition="silent", says=("why?",))
    why = next(e for e in events if e.kind == "coach_utterance" and e.data.get("intent") == "why")
    assert why.data["template"].startswith("why_observing") and not any(ch.isdigit() for ch in why.data["text"])
    assert any(e.kind == "decision" and e.data["reason"] == "condition_silent" for e in events)


def test_unknown_condition_and_step_before_start_are_clear_errors():
    scenario, domain = domain_of("fire-rescue")
    with pytest.raises(CoachbotError, match="unknown condition 'loud'"):
        create_session(scenario, domain, seed=0, condition="loud")
    with pytest.raises(CoachbotError, match="start"):
        create_session(scenario, domain, seed=0).step(UserTurn.tick())


def test_rescuer_learns_the_reported_room_is_empty():
    session, _ = play("fire-rescue", condition="silent")
    office = {session.world.state(c) for c in session.domain.room_cells("office", 3)}
    assert office & session.agent.belief.seen  # it went there and saw nobody
    assert session.agent.outcome == "timeout"


# --------------------------------------------------------------------------- world views
def _views():
    from coachbot.tui.cleaning_view import render_cleaning
    from coachbot.tui.grid_task_view import render_fire_rescue, render_navigation

    return {"navigation": render_navigation, "fire-rescue": render_fire_rescue, "cleaning": render_cleaning}


@pytest.mark.parametrize("target", TARGETS)
def test_world_views_fit_the_space_they_are_given(target):
    render = _views()[target.partition(":")[0]]
    session = open_scenario(target, seed=0)
    session.start()
    for _tick in range(4):
        for width, height in ((80, 24), (40, 24), (30, 10), (12, 4), (1, 1)):
            text = render(session.view(), session, max_width=width, max_height=height)
            rows = text.split("\n")
            assert len(rows) <= height
            assert all(row.cell_len <= width for row in rows), (width, height)
        if not session.finished:
            session.step(UserTurn.tick())
    full = render(session.view(), session, max_width=80, max_height=24).plain
    assert session.domain.name in full


def test_named_cells_are_drawn_as_the_coach_named_them():
    from coachbot.tui.grid_task_view import render_navigation

    session = open_scenario("navigation:blue_cells", seed=0)
    session.start()
    view = session.view()
    assert view.highlight and view.highlight_sign == 1
    assert "+" in render_navigation(view, session, max_width=80, max_height=24).plain


@pytest.mark.parametrize("sid", SCENARIO_IDS)
def test_world_views_are_registered(sid):
    from coachbot.tui.world import PlaceholderView, world_view_class

    assert world_view_class(sid) is not PlaceholderView


@pytest.mark.parametrize("target", ["navigation", "fire-rescue", "cleaning:cereals"])
async def test_tui_plays_the_scenario_in_80x24(tmp_path, target):
    from coachbot.tui.app import CoachApp

    app = CoachApp(open_scenario(target, seed=0), tmp_path / "t.mcap")
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "n")
        await pilot.press("slash", *"why?", "enter")
        await pilot.press("slash", *"how do you know?", "enter")
        chat = " ".join(" ".join(s.text for s in app.chat.lines).split())
        why, _, details = chat.rpartition("how do you know?")
        assert "my threshold of" in details  # every why_*_details variant says the threshold it crossed
        world = app.world
        rows = world.render().split("\n")
        assert len(rows) <= world.size.height and all(r.cell_len <= world.size.width for r in rows)
        await pilot.press("escape", "ctrl+q")
    assert replay_log(tmp_path / "t.mcap").identical


def test_study_episode_before_and_after():
    from coachbot.scenarios.reward_tasks.studies import _episode

    before = _episode(("cleaning", "cereals", 0.0, "silent", 0))
    after = _episode(("cleaning", "cereals", 0.0, "coach", 0))
    assert (before["return"], after["return"]) == (-80.0, 20.0)
    assert after["updates"] == 1 and before["updates"] == 0


@pytest.mark.parametrize("module", ["coachbot.sim.reward_belief", "coachbot.sim.domain_file", "coachbot.sim.grid_task",
                                    "coachbot.sim.navigation", "coachbot.sim.fire_rescue", "coachbot.sim.cleaning"])
def test_docstring_examples_run(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module))
    assert result.attempted > 0 and result.failed == 0


def test_once_over_the_silent_condition_does_not_offer_why():
    session, _ = play("navigation", condition="silent")
    while not session.finished:
        session.step(UserTurn.tick())
    said = [e.data for e in session.step(UserTurn.tick()) if e.kind == "coach_utterance"]
    assert [d["template"].rsplit(".", 1)[0] for d in said] == ["session_over_observing"]
    assert "why" not in said[0]["text"]


@pytest.mark.parametrize("name", ["", *SCENARIOS["navigation"].domain_files()])
def test_the_navigation_legend_lists_only_colours_drawn_on_the_map(name):
    # The legend listed colours that were not on the map.
    from coachbot.tui.grid_task_view import colour_style, render_navigation

    session = open_scenario(f"navigation:{name}" if name else "navigation", seed=0)
    session.start()
    d = session.domain
    for width, height in ((37, 19), (80, 24), (20, 8)):
        text = render_navigation(session.view(), session, max_width=width, max_height=height)
        rows = list(text.split("\n"))
        last = max((i for i, r in enumerate(rows) if "█" in r.plain), default=None)
        if last is None:
            continue
        map_rows, legend = rows[:last + 1], " ".join(r.plain for r in rows[last + 1:])
        if not legend.strip():  # no room for a legend at this size
            continue
        for c in d.colours:
            style = set(colour_style(c.name).split())
            on_map = any(style <= set(str(span.style).split()) for r in map_rows for span in r.spans)
            assert (f" {c.name}" in f" {legend}") == on_map, (c.name, width, height, legend)
