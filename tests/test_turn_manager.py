"""The turn manager: one intervention per turn, a priority queue, stale advice dropped, every turn
recorded."""

from __future__ import annotations

from coachbot.dialogue.turn_manager import PRIORITY, Intervention, TurnManager, priority_of
from coachbot.session.base import EventStream
from coachbot.session.turns import UserTurn


def _iv(source: str, turn: int, order: int = 0, text: str = "x") -> Intervention:
    return Intervention(source, priority_of(source), turn, order, {"speak": True, "reason": text},
                        ({"text": text, "template": "t"},))


def test_highest_priority_speaks_and_the_rest_wait_in_priority_order():
    m = TurnManager()
    plan = m.plan(1, [_iv("voi", 1, 0), _iv("rare", 1, 1), _iv("evacuation", 1, 2)])
    assert plan.speak.source == "evacuation"
    assert [i.source for i in plan.deferred] == ["rare", "voi"]
    plan = m.plan(2, [])
    assert plan.speak.source == "rare" and plan.speak.turn == 1
    assert m.plan(3, []).speak.source == "voi"
    assert m.plan(4, []).speak is None


def test_newer_advice_from_the_same_capability_supersedes_the_queued_one():
    m = TurnManager()
    m.plan(1, [_iv("evacuation", 1, 0), _iv("voi", 1, 1, "old")])
    plan = m.plan(2, [_iv("voi", 2, 0, "new"), _iv("evacuation", 2, 1)])
    assert [(i.decision["reason"], why) for i, why in plan.dropped] == [("old", "superseded")]
    assert plan.speak.source == "evacuation" and plan.speak.turn == 2
    assert [i.decision["reason"] for i in plan.deferred] == ["new"]


def test_queued_advice_goes_stale_after_ttl_turns():
    m = TurnManager(ttl=1)
    m.plan(1, [_iv("evacuation", 1, 0), _iv("voi", 1, 1), _iv("spear", 1, 2)])
    assert m.plan(2, []).speak.source == "spear"
    plan = m.plan(3, [])
    assert plan.speak is None and [(i.source, why) for i, why in plan.dropped] == [("voi", "stale")]


def test_unknown_capability_is_guidance_and_answers_outrank_everything():
    assert priority_of("something-new") == PRIORITY["guidance"]
    assert min(PRIORITY, key=PRIORITY.get) == "answer"


class _TwoVoices(EventStream):
    """A session whose tick makes two speak-decisions and one stay-silent decision."""

    scenario = "test"
    capability = "voi"

    def __init__(self):
        super().__init__()

    def start(self):
        self._started = True
        return self._flush()

    def _on_tick(self):
        self._emit("decision", {"speak": False, "reason": "below cost", "numbers": {"v": 0.1, "c": 0.5}})
        for k in range(2):
            self._emit("decision", {"speak": True, "reason": f"r{k}", "numbers": {"v": 1.0 + k}})
            self._emit("coach_utterance", {"text": f"line {k}", "template": f"t{k}"})

    def _on_say(self, text):
        self._emit("coach_utterance", {"text": f"you said {text}", "template": "echo", "intent": "why"})


def _said(events):
    return [e.data["text"] for e in events if e.kind == "coach_utterance"]


def test_session_speaks_one_intervention_per_turn_and_the_held_one_next_turn():
    s = _TwoVoices()
    start = s.start()
    assert start[-1].kind == "turn_plan" and start[-1].data["spoke"] == []
    first = s.step(UserTurn.tick())
    assert _said(first) == ["line 0"]
    plan = first[-1]
    assert plan.kind == "turn_plan" and plan.turn == 1
    assert plan.data["spoke"][0]["reason"] == "r0"
    assert [d["reason"] for d in plan.data["deferred"]] == ["r1"]
    assert plan.data["silent"] == [{"source": "voi", "reason": "below cost", "numbers": {"v": 0.1, "c": 0.5}}]
    # the user asks something: the answer goes out in place, and the held line after it
    second = s.step(UserTurn.say("why"))
    assert _said(second) == ["you said why", "line 1"]
    assert all(e.turn == 2 for e in second)
    assert second[-1].data["answers"] == 1 and second[-1].data["spoke"][0]["turn"] == 1
    third = s.step(UserTurn.say("ok"))
    assert _said(third) == ["you said ok"] and third[-1].data["spoke"] == []


def test_same_turns_give_the_same_plans():
    runs = []
    for _ in range(2):
        s = _TwoVoices()
        s.start()
        runs.append([e.to_json() for t in (UserTurn.tick(), UserTurn.tick(), UserTurn.say("x"))
                     for e in s.step(t)])
    assert runs[0] == runs[1]


def test_inspect_turn_says_why_the_coach_stayed_silent(tmp_path):
    import json
    import subprocess
    import sys

    from coachbot.session.recorder import SessionRecorder

    log = tmp_path / "two.mcap"
    s = _TwoVoices()
    with SessionRecorder(log, metadata={"scenario": "test"}) as rec:
        events = s.start() + s.step(UserTurn.tick()) + s.step(UserTurn.say("why"))
        for n, e in enumerate(events):
            rec.write(e, log_time_ns=n)
    out = subprocess.run([sys.executable, "-m", "coachbot", "inspect", str(log), "--turn", "1", "--json"],
                         capture_output=True, text=True, check=True).stdout
    got = json.loads(out)
    assert got["turn_plan"]["silent"][0]["reason"] == "below cost"
    text = subprocess.run([sys.executable, "-m", "coachbot", "inspect", str(log), "--turn", "1"],
                          capture_output=True, text=True, check=True, env={"COLUMNS": "200", "PATH": ""}).stdout
    assert "stayed silent: voi: below cost (c=0.5, v=0.1)" in text
    assert "held back (the floor was taken): voi: r1, decided at turn 1" in text
    bad = subprocess.run([sys.executable, "-m", "coachbot", "inspect", str(log), "--turn", "9"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "no turn 9" in bad.stderr


def test_the_inspector_shows_the_turn_managers_account():
    from coachbot.tui.inspector import inspector_lines

    s = _TwoVoices()
    events = s.start() + s.step(UserTurn.tick())
    text = "\n".join(t.plain for t in inspector_lines(events))
    assert "turn manager" in text
    assert "held back (the floor was taken): voi: r1" in text and "stayed silent: voi: below cost" in text
