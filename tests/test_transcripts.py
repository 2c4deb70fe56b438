"""Every transcript replays with --check; malformed transcripts are clear errors naming the turn."""

import pytest

from coachbot.cli import main
from coachbot.errors import InvalidTranscript
from coachbot.paths import transcripts_dir
from coachbot.session.reader import read_log
from coachbot.session.replay import run_transcript
from coachbot.session.transcript import load_transcript, parse_transcript

TRANSCRIPTS = sorted(transcripts_dir().glob("*.toml"))


def test_there_are_transcripts():
    assert any("evacuation" in p.read_text() for p in TRANSCRIPTS)


@pytest.mark.parametrize("path", TRANSCRIPTS, ids=lambda p: p.stem)
def test_transcript_replays_exactly(path, tmp_path):
    transcript = load_transcript(path)
    log = tmp_path / "t.mcap"
    results = list(run_transcript(transcript, log))
    assert len(results) == len(transcript.turns) + 1
    for r in results:
        assert r.ok, f"turn {r.number} ({r.label}): expected {r.expected}, got {r.got}"
    assert any(r.expected for r in results), "a transcript should expect some coach lines"
    assert read_log(log).complete


@pytest.mark.parametrize("path", TRANSCRIPTS, ids=lambda p: p.stem)
def test_replay_check_command_passes(path, tmp_path, capsys):
    assert main(["replay", str(path), "--check", "--log", str(tmp_path / "t.mcap")]) == 0


def test_check_fails_at_the_first_divergence(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[transcript]\nscenario = "evacuation"\nseed = 0\n\n[[turn]]\nsay = "why?"\n'
                   'coach = ["Something the coach never says."]\n\n[[turn]]\nsay = "help"\ncoach = []\n')
    assert main(["replay", str(bad), "--check", "--log", str(tmp_path / "t.mcap")]) == 1
    out = capsys.readouterr().out
    assert "divergence at turn 1" in out
    assert "Something the coach never says." in out
    assert "say 'help'" not in out  # stopped at the first divergence


BROKEN = [
    ("", "missing [transcript]"),
    ("[transcript]\nseed = 1\n", "scenario"),
    ('[transcript]\nscenario = "evacuation"\nseed = -1\n', "seed"),
    ('[transcript]\nscenario = "evacuation"\nseed = 1\nbogus = 2\n', "unknown keys"),
    ('[transcript]\nscenario = "evacuation"\nseed = 1\n[[turn]]\ntick = 0\n', "turn 1"),
    ('[transcript]\nscenario = "evacuation"\nseed = 1\n[[turn]]\nsay = "a"\n[[turn]]\nsay = "b"\ntick = 2\n', "turn 2"),
    ('[transcript]\nscenario = "evacuation"\nseed = 1\n[[turn]]\nsay = 3\n', "turn 1"),
    ('[transcript]\nscenario = "evacuation"\nseed = 1\n[[turn]]\nsay = "x"\ncoach = "not a list"\n', "turn 1"),
    ('[transcript]\nscenario = "evacuation"\nseed = 1\n[[turn]]\nsay = "x"\nsya = "typo"\n', "turn 1"),
    ("[transcript\n", "not valid TOML"),
]


@pytest.mark.parametrize("text,needle", BROKEN)
def test_malformed_transcripts(text, needle):
    with pytest.raises(InvalidTranscript) as err:
        parse_transcript(text, "broken.toml")
    assert "broken.toml" in str(err.value)
    assert needle in str(err.value)


def test_missing_transcript_file(tmp_path):
    with pytest.raises(InvalidTranscript, match="cannot read"):
        load_transcript(tmp_path / "nope.toml")


def test_each_scenario_has_three_transcripts_covering_its_intents():
    """At least three transcripts per scenario, together asking every intent that makes sense."""
    import tomllib
    from collections import defaultdict

    from coachbot.dialogue.intents import Parser
    from coachbot.dialogue.vocabulary import load_vocabulary
    from coachbot.registry import SCENARIOS

    asked: dict[str, set[str]] = defaultdict(set)
    count: dict[str, int] = defaultdict(int)
    for path in TRANSCRIPTS:
        head = tomllib.loads(path.read_text(encoding="utf-8"))
        target = head["transcript"]["scenario"]
        scenario = target.split(":")[0]
        count[scenario] += 1
        parser = Parser(load_vocabulary(target))
        asked[scenario] |= {parser.parse(t["say"]).name for t in head.get("turn", []) if "say" in t}
    questions = {"why", "why_not", "what_if", "what_do_you_do_when", "when_do_you", "why_didnt_you",
                 "where_are_you", "help", "repeat", "quit"}
    with_moves = {"minesweeper", "treasure", "sudoku", "two-rewards"}
    for scenario in SCENARIOS:
        want = set(questions)
        want |= {"explain", "yes", "no"} if scenario == "tabletop" else {"unknown"}
        want |= {"move"} if scenario in with_moves else set()
        assert count[scenario] >= 3, f"{scenario}: {count[scenario]} transcripts"
        assert want <= asked[scenario], f"{scenario} never asks {sorted(want - asked[scenario])}"
        assert asked[scenario] & {"yes", "no"}, f"{scenario}: no yes/no turn"
