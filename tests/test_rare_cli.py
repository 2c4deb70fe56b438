"""``coachbot bench rare --quick --json`` and ``coachbot study rare --json``: the JSON shapes."""

import json

from coachbot.cli import main
from coachbot.scenarios.rare_games.study import CONDITIONS, run_games, summarise


def test_bench_rare_quick_json(capsys):
    assert main(["bench", "rare", "--quick", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["benchmark"] == "rare"
    rows = out["rows"]
    assert {r["method"] for r in rows} == {"exact", "exact-pomegranate", "pruned-top8"}
    assert {r["domain"] for r in rows} == {"gridworld", "sudoku"}
    assert {r["factors"] for r in rows} == {3, 6, 10}
    for r in rows:
        assert {"method", "factors", "seconds", "agreement", "hypotheses"} <= set(r)
        assert r["hypotheses"] == 2 ** r["factors"] and r["seconds"] >= 0 and 0 <= r["agreement"] <= 1
    assert any("n=10" in n for n in out["notes"])


def test_study_rare_json(capsys):
    assert main(["study", "rare", "--participants", "4", "--workers", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["study"] == "rare"
    assert [r["condition"] for r in out["rows"]] == list(CONDITIONS)
    for r in out["rows"]:
        assert r["participants"] == 4
        assert r["terminations"] + r["completions"] + r["timeouts"] == 4
        assert {"interruptions", "moves_per_game", "interruptions_per_game"} <= set(r)
    none = out["rows"][0]
    assert none["interruptions"] == 0
    assert any("compliance model" in n for n in out["notes"])
    assert any("produced by this compliance model, not discovered" in n for n in out["notes"])
    assert out["settings"]["compliance"]["heed_justification"] > out["settings"]["compliance"]["heed_control"]


def test_study_results_do_not_depend_on_the_number_of_workers():
    assert summarise(run_games(3, seed=1, workers=1)) == summarise(run_games(3, seed=1, workers=2))
