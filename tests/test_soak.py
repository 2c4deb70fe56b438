"""The soak run: every scenario with random turns, errors counted and reported, memory rows."""

from __future__ import annotations


import coachbot.registry as scenarios
from coachbot.evaluate.soak import memory_rows, run_one, soak
from coachbot.registry import SCENARIOS
from coachbot.scenarios.study_args import StudyArgs


def test_soak_runs_every_scenario_without_errors():
    result = soak(StudyArgs(sessions=len(SCENARIOS), workers=1, seed=0))
    assert result["study"] == "soak" and result["ok"] and result["errors"] == []
    assert [r["percent"] for r in result["rows"]] == [25, 50, 75, 100]
    assert result["rows"][-1]["sessions_done"] == len(SCENARIOS)
    assert all(r["peak_rss_mb"] > 0 and r["errors"] == 0 for r in result["rows"])
    for sid in SCENARIOS:
        assert f"{sid} 1" in result["notes"][0]


def test_soak_sessions_are_deterministic(tmp_path):
    a = run_one((3, 11, str(tmp_path)))
    b = run_one((3, 11, str(tmp_path)))
    keep = ("scenario", "condition", "seed", "turns", "events", "error")
    assert {k: a[k] for k in keep} == {k: b[k] for k in keep}
    assert a["events"] > 0 and a["error"] is None and not list(tmp_path.iterdir())  # the log was removed


def test_a_failing_session_is_reported_not_raised(tmp_path, monkeypatch):
    def broken(target, *, seed, condition=None):
        raise RuntimeError("the world fell over")

    monkeypatch.setattr(scenarios, "open_scenario", broken)
    out = run_one((0, 0, str(tmp_path)))
    assert out["error"].startswith(f"session #0: {list(SCENARIOS)[0]} seed ")
    assert "RuntimeError: the world fell over" in out["error"] and "test_soak.py" in out["error"]


def test_memory_rows_report_the_worst_worker_at_each_checkpoint():
    results = [{"pid": i % 2, "peak_kb": 1024 * (10 + i), "rss_kb": 1024 * (5 + i), "error": None, "warnings": []}
               for i in range(8)]
    results[5]["error"] = "boom"
    rows = memory_rows(results)
    assert [r["sessions_done"] for r in rows] == [2, 4, 6, 8]
    assert [r["peak_rss_mb"] for r in rows] == [11.0, 13.0, 15.0, 17.0]
    assert [r["current_rss_mb"] for r in rows] == [6.0, 8.0, 10.0, 12.0]
    assert [r["errors"] for r in rows] == [0, 0, 1, 1]
