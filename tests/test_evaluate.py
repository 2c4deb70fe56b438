"""Log-based evaluation: measures on hand-built and real logs, truncation, JSON, SVG/HTML, a study reproduced."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from itertools import count
from pathlib import Path

import pytest

from coachbot.cli import main
from coachbot.evaluate.logs import evaluate_log, evaluate_logs
from coachbot.evaluate.metrics import pool
from coachbot.registry import open_scenario
from coachbot.session.runner import SessionRunner
from coachbot.session.events import Event
from coachbot.session.recorder import SessionRecorder
from coachbot.session.turns import UserTurn
from coachbot.scenarios.study_args import StudyArgs

S = 1_000_000_000  # one second in ns


def write_log(path: Path, meta: dict[str, str], events: list[tuple[int, Event]], attachments=None) -> Path:
    """Write ``events``, flushing at each new turn as the runner does (one chunk per turn)."""
    with SessionRecorder(path, metadata=meta, attachments=attachments) as rec:
        turn = None
        for t, e in events:
            if e.turn != turn:
                rec.flush()
                turn = e.turn
            rec.write(e, t)
    return path


def rec(turn: int, first: str, cell=(0, 0)) -> Event:
    """A recommendation made with the human at ``cell`` (the first square of its path)."""
    return Event("recommendation", turn, {"path": [list(cell)], "actions": [first], "goal": list(cell)})


def step(turn: int, action: str, cell=(0, 0)) -> Event:
    return Event("world_step", turn, {"action": action, "position": list(cell), "reward": 0.0, "step": turn})


def treasure_events() -> list[tuple[int, Event]]:
    """Four moves: followed, justified+followed, not followed, justified+not followed; 2 s, 3 s, 4 s, 6 s each."""
    return [
        (0, Event("session_started", 0, {"scenario": "treasure", "seed": 5, "condition": "auto"})),
        (0, rec(0, "east")),
        (2 * S, Event("user_turn", 1, {"kind": "tick"})), (2 * S, step(1, "east", (0, 1))),
        (2 * S, Event("justification", 1, {"kind": "global_policy", "numbers": {}})), (2 * S, rec(1, "south", (0, 1))),
        (2 * S, Event("coach_utterance", 1, {"text": "x", "template": "t.0"})),
        (5 * S, Event("user_turn", 2, {"kind": "say", "text": "s"})), (5 * S, step(2, "south", (1, 1))),
        (5 * S, rec(2, "dig", (1, 1))),
        (9 * S, Event("user_turn", 3, {"kind": "say", "text": "w"})), (9 * S, step(3, "west", (1, 0))),
        (9 * S, Event("justification", 3, {"kind": "local_policy", "numbers": {}})), (9 * S, rec(3, "north", (1, 0))),
        (15 * S, Event("user_turn", 4, {"kind": "say", "text": "e"})), (15 * S, step(4, "east", (1, 1))),
        (15 * S, Event("episode_end", 4, {"outcome": "timeout", "steps": 4, "return": 10.0, "found": 1, "lost": 0})),
    ]


def test_search_measures_from_a_hand_built_log(tmp_path):
    path = write_log(tmp_path / "t.mcap", {"scenario": "treasure", "condition": "auto", "seed": "5"}, treasure_events())
    m = evaluate_log(path)
    assert (m["moves"], m["complied"], m["justified_moves"], m["justified_complied"]) == (4, 2, 2, 1)
    assert m["compliance"] == pytest.approx(0.5) and m["compliance_justified"] == pytest.approx(0.5)
    assert m["seconds_per_move"] == pytest.approx((2 + 3 + 4 + 6) / 4)
    assert m["seconds_per_move_justified"] == pytest.approx((3 + 6) / 2)
    assert (m["targets_found"], m["justifications"], m["outcome"], m["questions"]) == (1, 2, "timeout", 3)
    assert m["coach_cells"] == [[0, 1]] and m["complete"] and not m["truncated"]


def test_none_condition_counts_the_turns_voi_would_have_justified(tmp_path):
    ev = treasure_events()
    ev = [(t, e) for t, e in ev if e.kind != "justification"]
    ev.insert(4, (2 * S, Event("decision", 1, {"speak": False, "reason": "condition_none", "numbers": {"voi": True}})))
    m = evaluate_log(write_log(tmp_path / "n.mcap", {"scenario": "treasure", "condition": "none"}, ev))
    assert (m["justified_moves"], m["justified_complied"], m["justifications"]) == (1, 1, 0)


def test_rare_and_parsec_measures_and_pooling(tmp_path):
    sudoku = [
        (0, Event("session_started", 0, {"scenario": "sudoku", "seed": 1, "condition": "control"})),
        (S, Event("decision", 1, {"speak": True, "reason": "would_fail", "numbers": {}})),
        (S, Event("coach_utterance", 1, {"text": "no", "template": "w.0", "highlight": [[4, 5]]})),
        (2 * S, Event("observation", 2, {"what": "reaction", "heeds": False, "learned": False})),
        (2 * S, Event("episode_end", 2, {"outcome": "unsolvable", "steps": 9, "moves": 7, "interruptions": 1})),
    ]
    tabletop = [
        (0, Event("session_started", 0, {"scenario": "tabletop", "seed": 1, "condition": "tree"})),
        (S, Event("repair_end", 3, {"outcome": "repaired", "questions": 2, "rounds": 1})),
        (S, Event("repair_end", 6, {"outcome": "exhausted", "questions": 5, "rounds": 2})),
    ]
    a = evaluate_log(write_log(tmp_path / "a.mcap", {"scenario": "sudoku", "condition": "control"}, sudoku))
    b = evaluate_log(write_log(tmp_path / "b.mcap", {"scenario": "tabletop", "condition": "tree"}, tabletop))
    assert (a["terminations"], a["interruptions"], a["moves"], a["compliance"], a["justifications"]) == (1, 1, 7, 0.0, 0)
    assert a["coach_cells"] == [[4, 5]]
    assert (b["repairs"], b["questions_per_repair"], b["repair_outcomes"]) == (2, 3.5, ["repaired", "exhausted"])
    b2 = dict(b, questions_per_repair=1.0, repairs=1)
    rows = {r["scenario"]: r for r in pool([a, dict(a, terminations=0, interruptions=3), b, b2])}
    assert rows["sudoku"]["terminations"] == 1 and rows["sudoku"]["interruptions_per_session"] == 2.0
    assert rows["tabletop"]["questions_per_repair"] == pytest.approx((2 + 5 + 1) / 3)


def test_truncated_log_is_counted_not_fatal(tmp_path):
    good = write_log(tmp_path / "good.mcap", {"scenario": "treasure", "condition": "auto"}, treasure_events())
    cut = tmp_path / "cut.mcap"
    data = good.read_bytes()
    from mcap.reader import make_reader

    with open(good, "rb") as f:  # cut inside the chunk of turn 3 (one chunk per turn)
        chunk = make_reader(f).get_summary().chunk_indexes[3]
    cut.write_bytes(data[: chunk.chunk_start_offset + chunk.chunk_length // 2])
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not a log")
    result = evaluate_logs([good, cut, junk], workers=1)
    assert result["truncated"] == 1 and len(result["sessions"]) == 2
    cut_row = next(s for s in result["sessions"] if s["path"] == str(cut))
    assert cut_row["truncated"] and "truncated" in cut_row["error"] and 0 < cut_row["moves"] < 4
    assert result["errors"] == [{"path": str(junk), "error": f"{junk}: not an MCAP file (bad magic bytes)"}]
    assert result["pooled"][0]["truncated"] == 1 and result["pooled"][0]["sessions"] == 2


def _play(path: Path, target: str, seed: int, turns: list[UserTurn], condition=None) -> SessionRunner:
    clock = count(0, S // 2)
    session = open_scenario(target, seed=seed, condition=condition)
    with SessionRunner(session, path, clock=lambda: next(clock)) as runner:
        runner.start()
        for t in turns:
            if runner.finished:
                break
            runner.step(t)
    return runner


def test_real_evacuation_session(tmp_path):
    runner = _play(tmp_path / "e.mcap", "evacuation", 1, [UserTurn.tick()] * 40)
    m = evaluate_log(tmp_path / "e.mcap")
    ev = runner.events
    assert m["moves"] == sum(e.kind == "world_step" for e in ev) > 0
    assert m["updates_spoken"] == sum(e.kind == "decision" and e.data["speak"] for e in ev)
    assert m["outcome"] == next(e.data["outcome"] for e in ev if e.kind == "episode_end")
    assert m["seconds_per_move"] == pytest.approx(0.5)  # the injected clock: half a second per turn
    assert m["coach_utterances"] == len(m["coach_cells"]) == sum(e.kind == "coach_utterance" for e in ev)


def test_real_treasure_session_compliance_against_the_session_itself(tmp_path):
    """Typed moves, some following the recommendation: the oracle is the live session's own recommendation."""
    session = open_scenario("treasure", seed=4)
    runner = SessionRunner(session, tmp_path / "t.mcap")
    runner.start()
    moves = followed = 0
    for i in range(20):
        suggested = session.rec.next_action
        here = session.world.human
        if i % 3 == 0:
            text = suggested
        else:
            text = next(m for m in ("north", "east", "south", "west", "dig") if m != suggested)
        played = session.played
        runner.step(UserTurn.say(text))
        if session.played > played:  # a wall bump is answered but is not a move
            moves += 1
            followed += text == suggested
        assert here is not None
    runner.close()
    m = evaluate_log(tmp_path / "t.mcap")
    assert m["moves"] == moves and m["complied"] == followed
    assert m["compliance"] == pytest.approx(followed / moves)


def test_json_output_shape(tmp_path, capsys):
    write_log(tmp_path / "a.mcap", {"scenario": "treasure", "condition": "auto"}, treasure_events())
    (tmp_path / "bad.mcap").write_bytes(b"")
    assert main(["eval", str(tmp_path / "a.mcap"), str(tmp_path / "bad.mcap"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert sorted(out) == ["errors", "pooled", "sessions", "truncated"]
    assert out["truncated"] == 0 and len(out["errors"]) == 1 and "empty" in out["errors"][0]["error"]
    (s,) = out["sessions"]
    assert s["compliance"] == 0.5 and "domain_toml" not in s
    (p,) = out["pooled"]
    assert (p["scenario"], p["condition"], p["sessions"], p["compliance_justified"]) == ("treasure", "auto", 1, 0.5)


class _Balanced(HTMLParser):
    VOID = {"meta", "br", "img", "hr", "input", "link"}

    def __init__(self):
        super().__init__()
        self.stack: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        pass

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, (tag, self.stack[-5:])
        self.stack.pop()


def test_svg_and_html_reports_are_written_and_well_formed(tmp_path, capsys):
    _play(tmp_path / "e.mcap", "evacuation", 2, [UserTurn.tick()] * 30)
    _play(tmp_path / "p.mcap", "tabletop", 1, [UserTurn.tick()] * 12)
    svg, html = tmp_path / "r.svg", tmp_path / "r.html"
    assert main(["eval", str(tmp_path), "--svg", str(svg), "--html", str(html)]) == 0
    root = ET.parse(svg).getroot()
    ns = "{http://www.w3.org/2000/svg}"
    assert root.tag == f"{ns}svg"
    rects = root.findall(f"{ns}rect")
    assert any(r.get("fill") == "#444" for r in rects)  # walls drawn from the attached domain.toml
    assert any(r.get("fill") == "#08519c" for r in rects)  # utterance squares
    texts = [t.text or "" for t in root.iter(f"{ns}text")]
    assert any("evacuation" in t for t in texts) and any("tabletop" in t for t in texts)  # heatmap + timeline
    page = html.read_text(encoding="utf-8")
    checker = _Balanced()
    checker.feed(page)
    checker.close()
    assert checker.stack == [] and "<svg" in page and "Pooled per scenario and condition" in page
    assert "sessions" in capsys.readouterr().out


def test_rare_study_is_reproduced_from_its_logs(tmp_path):
    """`coachbot study rare` with logs: evaluating the logs alone gives the study's per-condition table."""
    from coachbot.scenarios.rare_games.study import CONDITIONS, run_games, summarise

    study = {r["condition"]: r for r in summarise(run_games(2, seed=3, workers=1, logs=str(tmp_path)))}
    logs = sorted(tmp_path.glob("*.mcap"))
    assert len(logs) == 2 * len(CONDITIONS)
    pooled = {r["condition"]: r for r in evaluate_logs(logs, workers=1)["pooled"]}
    assert set(pooled) == set(CONDITIONS)
    for c in CONDITIONS:
        s, p = study[c], pooled[c]
        assert p["scenario"] == "sudoku" and p["sessions"] == s["participants"]
        assert p["terminations"] == s["terminations"]
        assert p["outcomes"].get("solved", 0) == s["completions"]
        assert p["outcomes"].get("timeout", 0) == s["timeouts"]
        assert p["interruptions"] == s["interruptions"]
        assert round(p["interruptions_per_session"], 3) == s["interruptions_per_game"]
        assert (round(p["heeded"], 3) if p["heeded"] is not None else None) == s["heeded"]
        assert round(p["moves"], 2) == s["moves_per_game"]


def test_justification_study_is_reproduced_from_its_logs(tmp_path):
    """`coachbot study justification --logs`: the logs alone give the study's per-condition table."""

    from coachbot.scenarios.search_games.studies import JUSTIFICATION_CONDITIONS, justification

    study = {r["condition"]: r for r in justification(
        StudyArgs(participants=1, seed=2, workers=1, logs=str(tmp_path)))["rows"]}
    pooled = {r["condition"]: r for r in evaluate_logs(sorted(tmp_path.glob("*.mcap")), workers=1)["pooled"]}
    assert set(pooled) == set(JUSTIFICATION_CONDITIONS)
    for c in JUSTIFICATION_CONDITIONS:
        s, p = study[c], pooled[c]
        assert p["scenario"] == "treasure" and p["sessions"] == s["participants"]
        assert round(p["compliance"], 3) == s["compliance"]
        cj = p["compliance_justified"]
        assert (round(cj, 3) if cj is not None else None) == s["compliance_during_justification"]
        assert round(p["targets_found"], 2) == s["targets_found"]
        assert round(p["moves"], 1) == s["moves"]
        assert round(p["seconds_per_move"], 2) == s["seconds_per_move"]
