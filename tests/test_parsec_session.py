"""The tabletop session: the failed run, "What went wrong?", the questions, the repaired run; replay of
its log; bad input; the TUI world view."""

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from coachbot.registry import SCENARIOS, open_scenario, resolve
from coachbot.scenarios.tabletop import session as tabletop_module
from coachbot.session.runner import SessionRunner
from coachbot.session.events import EVENT_SCHEMAS
from coachbot.session.reader import read_log
from coachbot.session.replay import replay_log
from coachbot.session.turns import UserTurn
from coachbot.sim.tabletop.repair import prepare

ROOT = Path(__file__).resolve().parent.parent


def lines(events, template=None):
    return [e.data["text"] for e in events if e.kind == "coach_utterance"
            and (template is None or e.data["template"].split(".")[0] == template)]


def templates(events):
    return [e.data["template"].split(".")[0] for e in events if e.kind == "coach_utterance"]


def watch(session):
    events = []
    while session.phase == "watching":
        events += session.step(UserTurn.tick())
    return events


def answer_truthfully(session, explanation):
    """Say the explanation, then answer every question as the task's oracle would, by typing."""
    events = watch(session) + session.step(UserTurn.say(explanation))
    while session.phase == "asking":
        events += session.step(UserTurn.say(str(session.oracle.answer(session.pending))))
    while not session.finished:
        events += session.step(UserTurn.tick())
    return events


def test_registered_with_handoff_as_default():
    s = SCENARIOS["tabletop"]
    assert s.default_domain == "handoff" and s.conditions[0] == "bayes"  # the best method by default
    assert {"handoff", "pouring", "cleaning"} <= set(s.domain_files())
    assert resolve("tabletop:pouring")[1].name == "pouring.toml"


@pytest.mark.parametrize("task,explanation,target", [
    ("handoff", "you spilled it, keep the mug level", "upright(cup)"),
    ("pouring", "pour it into the bowl, it moved", "above(cup, receptacle)"),
    ("cleaning", "keep the cup 40 cm away from me", "min_distance(cup, user, 40 cm)"),
])
def test_each_skill_is_repaired_through_the_session_and_its_log_replays(tmp_path, task, explanation, target):
    log = tmp_path / f"{task}.mcap"
    session = open_scenario(f"tabletop:{task}", seed=3)
    with SessionRunner(session, log) as runner:
        events = runner.start()
        assert lines(events, f"intro_{task}")
        s = runner.session
        while s.phase == "watching":
            events += runner.step(UserTurn.tick())
        assert templates(events)[-1] == "what_went_wrong"
        assert any(e.kind == "parsec_run" and not e.data["success"] for e in events)
        events += runner.step(UserTurn.say(explanation))
        while s.phase == "asking":
            events += runner.step(UserTurn.say(str(s.oracle.answer(s.pending))))
        while not runner.finished:
            events += runner.step(UserTurn.tick())
    end = [e for e in events if e.kind == "repair_end"]
    assert end and end[0].data["outcome"] == "repaired" and end[0].data["constraints"] == [target]
    assert templates(events)[-1] == "repaired"
    runs = [e for e in events if e.kind == "parsec_run"]
    assert not runs[0].data["success"] and runs[-1].data["success"]
    steps = [e for e in events if e.kind == "world_step"]
    assert len(steps) == sum(r.data["steps"] for r in runs)
    report = replay_log(log)
    assert report.identical and report.compared == len(read_log(log).events)
    for e in events:  # every event carries what its schema requires
        schema = EVENT_SCHEMAS.get(e.kind)
        if schema is not None:
            data = schema["properties"]["data"]
            assert set(data["required"]) <= set(e.data), (e.kind, e.data)
            for key, spec in data["properties"].items():
                if "enum" in spec and key in e.data:
                    assert e.data[key] in spec["enum"], (e.kind, key, e.data[key])


def test_same_seed_same_events_and_ticks_alone_play_the_whole_repair():
    def play(seed, condition):
        s = open_scenario("tabletop:pouring", seed=seed, condition=condition)
        events = s.start()
        while not s.finished:
            events += s.step(UserTurn.tick())
        return s, events

    a, ea = play(5, "tree-nlp")
    b, eb = play(5, "tree-nlp")
    assert [e.to_json() for e in ea] == [e.to_json() for e in eb]
    assert a.result.repaired
    assert any(e.kind == "parsec_answer" and e.data["by"] == "simulated" for e in ea)
    tree, et = play(5, "tree")
    assert lines(et, "tree_order") and tree.result.repaired
    assert tree.result.questions > a.result.questions


@pytest.mark.parametrize("condition,line", [("tree-nlp", "guessing"), ("bayes", "guessing_bayes")])
def test_nonsense_explanation_says_it_is_guessing(condition, line):
    for text in ("blorp zzz", ""):
        s = open_scenario("tabletop:handoff", seed=0, condition=condition)
        s.start()
        watch(s)
        events = s.step(UserTurn.say(text))
        assert templates(events)[:1] == [line] and s.phase == "asking"
        ranking = next(e for e in events if e.kind == "parsec_ranking")
        assert ranking.data["guessing"] and ranking.data["matches"] == {}


@pytest.mark.parametrize("condition,unsure", [("tree-nlp", "unsure_node"), ("bayes", "unsure_leaf")])
def test_dont_know_and_non_answers_and_why(condition, unsure):
    # Tree-NLP first confirms "you and a distance" (a node); bayes asks the one constraint that could change the motion
    s = open_scenario("tabletop:cleaning", seed=0, condition=condition)
    s.start()
    watch(s)
    s.step(UserTurn.say("You came too close to me"))
    q = s.pending
    why = s.step(UserTurn.say("why?"))
    assert "“close”" in lines(why, "why_question")[0] and s.pending is q
    assert bool(lines(why, "why_bayes") + lines(why, "why_bayes_sure") + lines(why, "why_bayes_only")) == (
        condition == "bayes")
    if condition == "bayes":  # the planner leaves one constraint that could change the motion: it says so
        assert lines(why, "why_bayes_only") and q.probability == 1.0
    assert templates(s.step(UserTurn.say("banana"))) == ["answer_yes_no"] and s.pending is q
    events = s.step(UserTurn.say("I don't know"))
    assert templates(events)[0] == unsure
    answer = next(e for e in events if e.kind == "parsec_answer")
    assert answer.data["answer"] == "unsure"
    assert s.phase == "asking" and s.pending is not q
    rest = []
    while s.phase == "asking":
        rest += s.step(UserTurn.say(str(s.oracle.answer(s.pending))))
    while not s.finished:
        rest += s.step(UserTurn.tick())
    assert s.result.repaired


def test_bad_distances_are_asked_again():
    s = open_scenario("tabletop:cleaning", seed=0)
    s.start()
    watch(s)
    s.step(UserTurn.say("keep the cup farther away from me"))  # no number in it (bayes would take "40 cm")
    while s.phase == "asking" and s.pending.__class__.__name__ == "Confirm":
        s.step(UserTurn.say(str(s.oracle.answer(s.pending))))
    said = {}
    for text in ("-5 cm", "3 km", "I don't know", "banana", "half a metre"):
        said[text] = templates(s.step(UserTurn.say(text)))
    assert said["-5 cm"] == ["value_out_of_range"]  # it says what to give; the question is not asked again
    assert said["3 km"][0] == "value_out_of_range"
    assert said["I don't know"][0] == "value_dont_know"
    assert said["banana"][0] == "value_unparsed"
    assert "added" in said["half a metre"]
    while not s.finished:
        s.step(UserTurn.tick())
    assert s.result.repaired and s.result.constraints[0].number(2) == 50.0


def test_bayes_takes_the_number_from_the_explanation():
    s = open_scenario("tabletop:cleaning", seed=0)
    s.start()
    watch(s)
    events = s.step(UserTurn.say("keep the cup 40 cm away from me"))
    while s.phase == "asking":
        assert s.pending.__class__.__name__ == "Confirm"  # never asked for the number
        events += s.step(UserTurn.say(str(s.oracle.answer(s.pending))))
    assert lines(events, "value_stated") and "40 cm" in lines(events, "value_stated")[0]
    while not s.finished:
        s.step(UserTurn.tick())
    assert s.result.repaired and s.result.constraints[0].number(2) == 40.0 and s.result.value_questions == 0


def test_a_mistaken_yes_to_a_distance_can_be_taken_back():
    # Handoff: the user wrongly confirms "keep the cup away from me", which no distance can satisfy
    # (the cup has to reach them). Saying "no" to the distance question drops it and asks again.
    s = open_scenario("tabletop:handoff", seed=0, condition="tree-nlp")  # bayes never offers it: no plan keeps it
    s.start()
    watch(s)
    s.step(UserTurn.say("the cup came too close to me"))
    for _ in range(20):
        if type(s.pending).__name__ != "Confirm":
            break
        node = s.pending.node
        s.step(UserTurn.say("yes" if "min_distance" in node.id or "user" in node.id or "human" in node.id
                            else "no"))
    assert type(s.pending).__name__ == "AskValue"
    events = s.step(UserTurn.say("no, never mind"))
    assert "withdrawn" in templates(events)
    assert type(s.pending).__name__ == "Explain" and not s.finished
    answers = [e.data["answer"] for e in events if e.kind == "parsec_answer"]
    assert answers == ["no"]


def test_limited_vocabulary_ends_with_a_clear_message():
    s = open_scenario("tabletop:handoff_limited", seed=0)
    events = s.start()
    while not s.finished:
        events += s.step(UserTurn.tick())
    assert templates(events)[-1] == "exhausted"
    assert next(e for e in events if e.kind == "repair_end").data["outcome"] == "exhausted"
    assert templates(s.step(UserTurn.tick())) == ["session_over"]


def test_quit_and_typing_during_the_run():
    s = open_scenario("tabletop:handoff", seed=0)
    s.start()
    events = s.step(UserTurn.say("you spilled the coffee"))  # typed while the run plays: the run is shown to its end
    assert templates(events)[0] == "watching" and s.phase == "asking"
    events = s.step(UserTurn.say("quit"))
    said = [e for e in events if e.kind == "coach_utterance"]
    assert s.finished and said[-1].data.get("intent") == "quit"
    assert next(e for e in events if e.kind == "repair_end").data["outcome"] == "quit"



def test_an_explanation_typed_during_the_run_is_used_once_the_run_ends():
    s = open_scenario("tabletop:handoff", seed=0)
    s.start()
    events = s.step(UserTurn.say("you spilled it, keep the mug level"))
    said = templates(events)
    assert said[0] == "watching" and "taking_early_explanation" in said
    assert any(e.kind == "parsec_question" and e.data["kind"] == "confirm" for e in events)
    s2 = open_scenario("tabletop:handoff", seed=0)
    s2.start()
    # not an explanation: the run keeps playing at its own pace (a typo must not fast-forward it)
    assert templates(s2.step(UserTurn.say("ok"))) == ["yes_no_nothing"] and s2.phase == "watching"
    assert templates(s2.step(UserTurn.say("whyy"))) == ["watching_unclear"] and s2.phase == "watching"


def test_what_is_said_is_never_dropped_or_misread():
    # a complaint typed while the repaired run plays, when that run goes fine, is acknowledged
    s = open_scenario("tabletop:cleaning", seed=0)
    s.start()
    for _ in range(13):
        s.step(UserTurn.tick())
    said = templates(s.step(UserTurn.say("you knocked over the laptop")))
    assert said[-1] == "early_unused" and s.result.repaired
    # at "What went wrong?": a bare "why not" or a yes is no explanation (no guessing on it)
    s = open_scenario("tabletop:pouring", seed=2)
    s.start()
    for _ in range(10):
        s.step(UserTurn.tick())
    assert templates(s.step(UserTurn.say("why not")))[0] == "question_unclear"
    assert templates(s.step(UserTurn.say("yes")))[0] == "explain_in_words"
    assert type(s.pending).__name__ == "Explain"
    s.step(UserTurn.say("You poured it on the table, the bowl is over there now"))
    assert templates(s.step(UserTurn.say("why not?")))[0] == "why_question"  # after a question: why this one
    for both in ("yes no", "no, yes", "yeah nope"):
        assert templates(s.step(UserTurn.say(both)))[0] == "answer_yes_no"  # contradicts itself: asked again
    assert type(s.pending).__name__ == "Confirm"


def test_the_simulated_person_withdraws_a_constraint_it_never_wanted():
    # the user says yes to min_distance in pouring; the person at the table (target: above) is then
    # asked for the distance on a tick: they withdraw it rather than answer "" forever
    s = open_scenario("tabletop:pouring", seed=2)
    s.start()
    for _ in range(10):
        s.step(UserTurn.tick())
    s.step(UserTurn.say("you came too close to me"))
    while type(s.pending).__name__ == "Confirm":
        s.step(UserTurn.say("yes"))
    assert type(s.pending).__name__ == "AskValue"
    assert "withdrawn" in templates(s.step(UserTurn.tick()))

def test_without_wordnet_it_says_so_once(monkeypatch):
    monkeypatch.setattr(tabletop_module, "prepare", lambda d: prepare(d, use_wordnet=False))
    s = open_scenario("tabletop:handoff", seed=0)
    events = s.start()
    events += answer_truthfully(s, "keep the cup upright")
    assert templates(events).count("no_wordnet") == 1
    assert s.metadata()["wordnet"] == "no" and s.result.repaired
    assert not any(e.data.get("wordnet") for e in events if e.kind == "parsec_ranking")


def test_headless_play_runs_the_demo_and_replays(tmp_path):
    log = tmp_path / "demo.mcap"
    out = subprocess.run([sys.executable, "-m", "coachbot", "play", "tabletop:pouring", "--log", str(log), "--json"],
                         capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    assert summary["scenario"] == "tabletop" and summary["log"] == str(log)
    assert "Fixed" in out.stderr or "fixed" in out.stderr
    assert replay_log(log).identical


# --------------------------------------------------------------------------- the TUI
async def test_tui_shows_the_run_and_pauses_for_questions(tmp_path):
    from coachbot.tui.app import ChatInput, CoachApp
    from coachbot.tui.tabletop_view import TabletopWorldView, render_tabletop

    log = tmp_path / "tui.mcap"
    app = CoachApp(open_scenario("tabletop:handoff", seed=0), log)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        assert isinstance(app.world, TabletopWorldView)
        first = app.world.render().plain
        assert "c" in first and "U" in first and "tilt" in first
        for _ in range(4):
            await pilot.press("plus")
        await pilot.press("space")
        deadline = time.monotonic() + 60
        while app.runner.session.phase == "watching" and time.monotonic() < deadline:
            await pilot.pause(0.05)
        await pilot.pause()
        assert app.runner.session.phase == "asking"
        assert app.playing is False and isinstance(app.focused, ChatInput)  # paused for the question
        assert "failed" in app.world.render().plain
        await pilot.press(*"you spilled it, keep the mug level", "enter")
        s = app.runner.session
        while s.phase == "asking":
            await pilot.press(*str(s.oracle.answer(s.pending)), "enter")
        deadline = time.monotonic() + 60
        while not app.runner.finished and time.monotonic() < deadline:
            await pilot.pause(0.05)
        await pilot.pause()
        assert app.runner.finished and "upright(cup)" in app.world.render().plain
        assert isinstance(app.focused, ChatInput)  # the focus stays in the input after the repair
        await pilot.press("escape", "ctrl+q")
    assert read_log(log).complete and replay_log(log).identical
    # The view fits any size it is given.
    s = open_scenario("tabletop:cleaning", seed=0)
    s.start()
    for w, h in ((80, 40), (30, 12), (12, 5), (1, 1)):
        text = render_tabletop(s.view(), max_width=w, max_height=h)
        rows = text.plain.split("\n")
        assert len(rows) <= h and all(len(r) <= w for r in rows)


def test_a_number_no_motion_keeps_is_said_once_and_the_question_is_not_repeated():
    """handoff_limited: the distance question is asked once; each number planning cannot keep is
    said, the re-ask asks for another number, and after the last try nothing is called "still wrong"."""
    from coachbot.parsec.loop import AskValue

    s = open_scenario("tabletop:handoff_limited", seed=0, condition="tree-nlp")  # its walk reaches the distance
    s.start()
    while s.phase == "watching" or s.pending is None:
        s.step(UserTurn.tick())
    lines: list[str] = []
    keys: list[str] = []
    for text in ("keep the cup upright", "yes", "yes", "30 cm", "30 cm", "30 cm"):
        if text == "30 cm":
            assert isinstance(s.pending, AskValue)
        for e in s.step(UserTurn.say(text)):
            if e.kind == "coach_utterance":
                lines.append(e.data["text"])
                keys.append(e.data["template"].split(".")[0])
    assert keys.count("value_min_distance") == 1
    assert keys.count("value_infeasible") == 3 and keys.count("value_try_another") == 2
    assert keys[-1] == "what_else" and "still_wrong" not in keys
    assert all(lines)


def test_why_during_the_repaired_run_says_it_is_the_repair_not_the_trained_motion():
    s = open_scenario("tabletop:handoff", seed=0)
    s.start()
    watch(s)
    s.step(UserTurn.say("keep the cup upright"))
    while s.phase == "asking":
        s.step(UserTurn.say(str(s.oracle.answer(s.pending))))
    assert s.phase == "watching" and s.run.constraints  # the repaired run plays
    said_ = lines(s.step(UserTurn.say("quick question: why did that work?")))
    assert len(said_) == 1 and "trying again" in said_[0] and "upright" in said_[0]
    assert "trained on" not in said_[0]


def test_bayes_takes_a_relation_word_alone_and_says_so_on_why():
    """"keep it straight" names no thing: Tree-NLP guesses, bayes asks about keeping the cup upright
    at once, and its "why?" names the word it went by."""
    s = open_scenario("tabletop:handoff", seed=0, condition="bayes")
    s.start()
    watch(s)
    events = s.step(UserTurn.say("ugh, keep it straight"))
    assert "guessing_bayes" not in templates(events) and s.pending.node.id == "upright(cup)"
    why = s.step(UserTurn.say("why?"))
    assert "“straight”" in lines(why, "why_question")[0]
    t = open_scenario("tabletop:handoff", seed=0, condition="tree-nlp")
    t.start()
    watch(t)
    assert templates(t.step(UserTurn.say("ugh, keep it straight")))[:1] == ["guessing"]


@pytest.mark.parametrize("line", ["wyh?", "hwy", "whyy?", "why do you ask?", "why that?"])
def test_a_why_in_other_words_during_a_question_is_answered_not_taken_as_a_bad_answer(line):
    """Tried in tmux: "wyh?" right after a yes/no question got "Please answer yes or no"."""
    s = open_scenario("tabletop:cleaning", seed=0)
    s.start()
    watch(s)
    s.step(UserTurn.say("that was uncomfortable"))
    q = s.pending
    said = templates(s.step(UserTurn.say(line)))
    assert "answer_yes_no" not in said and said[0].startswith("why") and s.pending is q
