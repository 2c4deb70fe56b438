"""What every registered scenario must have, checked once per scenario id (from the registry).

Each scenario's events validate against their JSON Schemas (``coachbot.session.events``, the same
schemas the recorder writes into every log), the same seed gives the same events, it has a world
view, a vocabulary and help text, and at least 3 transcripts.
"""

from __future__ import annotations

import json

import jsonschema
import pytest

from coachbot.dialogue.vocabulary import vocabulary_for
from coachbot.paths import dialogues_dir, transcripts_dir
from coachbot.registry import SCENARIOS, load_domain, load_entry, open_scenario, resolve
from coachbot.session.runner import SessionRunner
from coachbot.session.events import EVENT_SCHEMAS, GENERIC_SCHEMA, Event, schema_for
from coachbot.session.replay import run_transcript
from coachbot.session.transcript import load_transcript
from coachbot.session.turns import UserTurn

IDS = sorted(SCENARIOS)
#: A short scripted session: the plumbing questions, then the world runs a few steps.
SCRIPT = (UserTurn.say("help"), UserTurn.say("where are you?"), UserTurn.tick(), UserTurn.say("why?"),
          UserTurn.tick(), UserTurn.tick(), UserTurn.say("repeat"), UserTurn.tick())


def _transcripts(sid: str) -> list:
    found = [load_transcript(p) for p in sorted(transcripts_dir().glob("*.toml"))]
    return [t for t in found if resolve(t.scenario)[0].id == sid]


def _scripted(sid: str, seed: int) -> list[Event]:
    runner = SessionRunner(open_scenario(sid, seed=seed), None)
    try:
        events = list(runner.start())
        for turn in SCRIPT:
            if runner.finished:
                break
            events += runner.step(turn)
        return events
    finally:
        runner.close()


def _invalid(events: list[Event]) -> list[str]:
    problems = []
    for e in events:
        if e.kind not in EVENT_SCHEMAS:
            problems.append(f"turn {e.turn}: {e.kind} has no schema of its own")
            continue
        for err in jsonschema.Draft202012Validator(schema_for(e.kind)).iter_errors(json.loads(e.to_json())):
            problems.append(f"turn {e.turn}: {e.kind}: {err.message} at {list(err.absolute_path)}")
    return problems


def test_the_schemas_are_valid_and_tight():
    for kind, schema in EVENT_SCHEMAS.items():
        jsonschema.Draft202012Validator.check_schema(schema)
        assert schema != GENERIC_SCHEMA, kind
    assert _invalid([Event("decision", 1, {"speak": "yes", "reason": "r"})])
    assert _invalid([Event("world_step", 1, {"position": [1], "action": "east", "reward": 0, "step": 1})])
    assert _invalid([Event("coach_utterance", 0, {"text": 3, "template": "intro.0"})])
    assert _invalid([Event("episode_end", 2, {"outcome": "exploded", "steps": 1})])
    assert _invalid([Event("something_new", 0, {})])
    assert not _invalid([Event("decision", 1, {"speak": True, "reason": "r"})])


@pytest.mark.parametrize("sid", IDS)
def test_scenario_conforms(sid):
    spec = SCENARIOS[sid]
    assert spec.family in ("spear", "search", "rare", "parsec"), spec.family
    assert spec.conditions and spec.default_path().is_file()
    assert spec.dialogues and all((dialogues_dir() / f"{name}.toml").is_file() for name in spec.dialogues)

    # the same seed gives the same events
    first = _scripted(sid, 5)
    again = _scripted(sid, 5)
    assert [e.to_json() for e in first] == [e.to_json() for e in again]
    assert first[0].kind == "session_started" and first[0].data["scenario"] == sid

    # every event of the scripted session and of the scenario's transcripts validates
    transcripts = _transcripts(sid)
    events = list(first)
    for t in transcripts:
        for result in run_transcript(t, None):
            events += result.events
    assert _invalid(events) == []

    # help text: "help" is answered with a line of intent help
    helps = [e for e in first if e.kind == "coach_utterance" and e.data.get("intent") == "help"]
    assert helps and all(e.data["text"].strip() for e in helps)

    # a world view, a vocabulary
    from coachbot.tui.world import PlaceholderView, WorldView, world_view_class

    assert spec.world_view
    view = load_entry(spec.world_view)
    assert issubclass(view, WorldView) and world_view_class(sid) is view and view is not PlaceholderView
    domain = load_domain(spec, spec.default_path().read_text(encoding="utf-8"), str(spec.default_path()))
    vocabulary = vocabulary_for(sid, domain)
    assert vocabulary.scenario == sid
    assert vocabulary.entities

    # at least 3 transcripts
    assert len(transcripts) >= 3, [t.path for t in transcripts]
