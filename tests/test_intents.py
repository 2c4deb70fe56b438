"""The intent parser: tuned phrases, held-out phrasings (>= 90%), grounding, `coachbot parse`, and
property-based tests of the parser and the transcript loader."""

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from coachbot.cli import main
from coachbot.dialogue.intents import ALL_INTENTS, INTENTS, Parser, parse
from coachbot.dialogue.vocabulary import Entity, Vocabulary, load_vocabulary
from coachbot.errors import InvalidTranscript
from coachbot.session.transcript import parse_transcript
from coachbot.wordnet_setup import find_wordnet

DATA = Path(__file__).parent / "data"
SCENARIOS = ("evacuation", "sudoku", "tabletop", "treasure", "minesweeper", "two-rewards")
_PARSERS: dict[str, Parser] = {}


def parser(scenario: str) -> Parser:
    if scenario not in _PARSERS:
        _PARSERS[scenario] = Parser(load_vocabulary(scenario))
    return _PARSERS[scenario]


def _rows(name: str) -> list[list[str]]:
    text = (DATA / name).read_text(encoding="utf-8")
    return [line.split("\t") for line in text.splitlines() if line.strip() and not line.startswith("#")]


TRAIN = _rows("intents_train.txt")  # scenario, text, intent
HELDOUT = _rows("intents_heldout.tsv")  # text, scenario, intent
#: A second held-out batch, written later and likewise never tuned on (its misses are left as they are).
HELDOUT_B = _rows("intents_heldout_b.tsv")
#: A third batch for the eight other scenarios, written blind after their vocabularies landed.
HELDOUT_C = _rows("intents_heldout_c.tsv")
#: A fourth batch: the follow-ups (details, thanks, rules, meaning, where_goal), guess and
#: swapped letters, committed before the rules for them were written.
HELDOUT_D = _rows("intents_heldout_d.tsv")


@pytest.mark.parametrize("scenario,text,intent", TRAIN)
def test_tuning_phrases(scenario, text, intent):
    assert parser(scenario).parse(text).name == intent


def test_heldout_accuracy_is_at_least_90_percent():
    assert len(HELDOUT) >= 60
    assert {i for _, _, i in HELDOUT + HELDOUT_D} == set(ALL_INTENTS)  # every intent is represented
    rows = HELDOUT + HELDOUT_B + HELDOUT_C + HELDOUT_D
    misses = [(t, s, i, parser(s).parse(t).name) for t, s, i in rows if parser(s).parse(t).name != i]
    accuracy = 1 - len(misses) / len(rows)
    assert accuracy >= 0.9, misses


def test_heldout_is_not_in_the_tuning_list():
    def key(t):
        return " ".join(t.lower().replace("?", " ").split())

    train = {(s, key(t)) for s, t, _ in TRAIN}
    assert not [t for t, s, _ in HELDOUT + HELDOUT_B + HELDOUT_C + HELDOUT_D if (s, key(t)) in train]


def test_parse_without_vocabulary_keeps_the_shared_intents():
    # Sessions that only know the shared intents keep their old behaviour.
    assert parse("why not the north exit?").name == "why"
    assert parse("what if I go north?").name == "unknown"
    assert parse("where are you?").name == "where_are_you"
    names = [parse(t).name for t in ("why", "help", "repeat", "quit", "yes", "no", "blorp")]
    assert names == ["why", "help", "repeat", "quit", "yes", "no", "unknown"]


def test_evacuation_slots_are_grounded_to_ids():
    p = parser("evacuation")
    assert p.parse("why not the front door?").slots == {"alternative": "front", "kind": "exit"}
    assert p.parse("what happens if I go through the kitchen?").slots == {"region": "kitchen"}
    assert p.parse("what if they go thru the kitchn").slots == {"region": "kitchen"}  # fuzzy
    assert p.parse("when do you go north?").slots == {"action": "north"}
    assert p.parse("what do you do when you're in the living room").slots == {"region": "living_room"}
    assert p.parse("what if I go to row 3 column 4?").slots == {"cell": "3,4"}
    assert p.parse("what if I go to (3, 4)?").slots == {"cell": "3,4"}
    assert p.parse("why the back door and not the front door?").slots["alternative"] == "front"


def test_moves_reuse_the_scenario_grammars():
    assert parser("sudoku").parse("stage red at 2 3").to_data() == {
        "intent": "move", "slots": {"move": "stage", "colour": "red", "cell": "2,3"}}
    assert parser("sudoku").parse("pick magenta").slots == {"move": "invalid", "reason": "unknown_colour",
                                                           "word": "magenta"}
    assert parser("sudoku").parse("return").slots == {"move": "return"}
    assert parser("treasure").parse("n").slots == {"move": "north"}  # in the search games n is north
    assert parser("evacuation").parse("n").name == "no"  # elsewhere it is no
    assert parser("two-rewards").parse("go west").slots == {"move": "west"}
    assert parser("minesweeper").parse("defuse").slots == {"move": "goal"}


def test_free_text_is_explain_only_in_the_tabletop():
    said = parser("tabletop").parse("you held the cup over the laptop")
    assert said.name == "explain" and said.slots["text"] == "you held the cup over the laptop"
    assert said.slots.get("object") == "laptop"
    assert parser("evacuation").parse("you held the cup over the laptop").name == "unknown"


def test_grounding_without_wordnet_is_exact_or_fuzzy():
    v = Vocabulary("x", (Entity("region", "kitchen", ("the kitchen", "kitchen")),
                         Entity("region", "living_room", ("living room",))), wordnet=False)
    assert v.ground("the kitchen").id == "kitchen"
    assert v.ground("livng room").id == "living_room"
    assert v.ground("the parlour") is None


@pytest.mark.skipif(not find_wordnet().ok, reason="WordNet corpus not available")
def test_wordnet_similarity_is_the_fallback():
    v = load_vocabulary("evacuation")
    assert v.ground("the parlour").id == "living_room"
    assert v.ground("the corridor").id == "hallway"
    assert v.ground("the lounge") is None  # as close to the kitchen as to the living room: ambiguous


def test_cli_parse_json_and_file(tmp_path, capsys):
    assert main(["parse", "why not the front door?", "--scenario", "evacuation", "--json"]) == 0
    want = {"intent": "why_not", "slots": {"alternative": "front", "kind": "exit"}}
    assert json.loads(capsys.readouterr().out) == want
    f = tmp_path / "phrases.txt"
    f.write_text("go east\nwhy?\nhelp\n", encoding="utf-8")
    assert main(["parse", "--file", str(f), "--scenario", "treasure"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [o["intent"] for o in out] == ["move", "why", "help"] and out[0]["slots"] == {"move": "east"}
    assert main(["parse", "--file", str(tmp_path / "missing.txt")]) == 2
    assert "cannot read" in capsys.readouterr().err
    assert main(["parse", "hi", "--scenario", "nowhere"]) == 2


# ---------------------------------------------------------------------- properties
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(max_size=80), st.sampled_from(SCENARIOS))
def test_parser_never_crashes_and_names_a_known_intent(text, scenario):
    intent = parser(scenario).parse(text)
    assert intent.name in ALL_INTENTS
    assert all(isinstance(k, str) and isinstance(v, str) for k, v in intent.slots.items())
    assert parse(text).name in INTENTS + ("unknown",)


_WORDS = ["why", "not", "what", "if", "do", "you", "when", "didnt", "go", "north", "the", "kitchen", "front", "door",
          "where", "are", "row", "3", "column", "(", ",", ")", "?", "stage", "red", "at", "2", "instead", "of"]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(_WORDS), max_size=12), st.sampled_from(SCENARIOS))
def test_parser_on_question_like_word_salad(words, scenario):
    assert parser(scenario).parse(" ".join(words)).name in ALL_INTENTS


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(max_size=300))
def test_transcript_loader_raises_only_invalid_transcript(text):
    try:
        parse_transcript(text, "t.toml")
    except InvalidTranscript:
        pass


_TOML_BITS = ["[transcript]\n", "[[turn]]\n", 'scenario = "evacuation"\n', "seed = 0\n", 'say = "why?"\n',
              "tick = 3\n", 'tick = "end"\n', "coach = []\n", 'coach = ["x"]\n', "start = []\n", "seed = -1\n",
              'say = 3\n', "tick = 0\n", 'description = "d"\n', "extra = 1\n", "coach = [1]\n", 'condition = "coach"\n']


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(_TOML_BITS), max_size=10))
def test_structured_transcripts_raise_only_invalid_transcript(bits):
    try:
        parse_transcript("".join(bits), "t.toml")
    except InvalidTranscript:
        pass


def test_a_word_naming_an_exit_and_a_direction():
    p = parser("evacuation:office")  # it has a west exit
    assert p.parse("when do you go west").slots == {"action": "west"}
    assert p.parse("when do you take the west exit?").slots == {"exit": "west"}
    assert p.parse("why not west?").slots == {"alternative": "west", "kind": "exit"}


def test_typo_correction_leaves_real_words_alone():
    p = parser("evacuation")
    assert p.parse("would it be safe to walk through the hallway").name == "what_if"
    assert p.parse("whta hapens if they go thru the kitchen").name == "what_if"


def test_fillers_in_front_of_a_question_are_dropped():
    from coachbot.dialogue.vocabulary import vocabulary_for

    p = Parser(vocabulary_for("evacuation"))
    for text in ("ok, why?", "but why?", "so why?", "hmm... why?", "Well, why?"):
        assert parse(text).name == "why" and p.parse(text).name == "why", text
    assert p.parse("well, why not the front door?").to_data() == p.parse("why not the front door?").to_data()
    assert parse("ok").name == "yes" and p.parse("right").name == "yes"  # alone, a filler keeps its meaning


@pytest.mark.parametrize("text,name", [("quick question: why did that work?", "why"), ("sorry, why?", "why"),
                                       ("hey coach, where are you?", "where_are_you"), ("btw, where are you?", "where_are_you")])
def test_a_lead_in_before_a_question_does_not_hide_it(text, name):
    # "quick question: why did that work?" typed after a tabletop repair was read as an explanation
    assert parse(text).name == name
