"""Tables that fit 80 columns (wrapped, never cut), --csv on every --json command, XDG_CONFIG_HOME."""

from __future__ import annotations

import argparse
import csv
import io
import json
import tomllib
from pathlib import Path

from rich.console import Console

from coachbot.cli import build_parser, main
from coachbot.tables import csv_rows, print_table, to_csv

REPO = Path(__file__).resolve().parent.parent


def _render(rows, columns, **kw) -> str:
    out = io.StringIO()
    print_table(Console(file=out, width=80), "t", rows, columns, **kw)
    return out.getvalue()


def test_a_wide_table_is_split_and_wrapped_to_80_columns():
    columns = ["participant_condition"] + [f"measure_number_{i}" for i in range(12)]
    rows = [{"participant_condition": f"condition-{k}-with-a-rather-long-name-{'x' * 30}",
             **{f"measure_number_{i}": 1000.5 * i + k for i in range(12)}} for k in range(3)]
    text = _render(rows, columns, keys=["participant_condition"], right=lambda c: c != "participant_condition")
    lines = text.splitlines()
    assert max(len(line) for line in lines) <= 80
    assert "…" not in text
    assert "(1/" in text  # more than one part
    flat = "".join(text.split())
    for i in range(12):
        assert f"measure_number_{i}" in flat.replace("│", "").replace("┃", "")
    for k in range(3):
        assert f"{1000.5 * 11 + k:g}" in text  # the last column's numbers are all there
    # the key column is in every part
    parts = text.split(" t (")[1:]
    assert len(parts) >= 2
    assert all("participant_condition" in part and "condition-0" in part for part in parts)


def test_piped_bench_and_eval_tables_fit_80_columns(tmp_path, capsys):
    assert main(["play", "evacuation", "--headless", "--log", str(tmp_path / "a.mcap")]) == 0
    assert main(["play", "sudoku", "--headless", "--log", str(tmp_path / "b.mcap")]) == 0
    capsys.readouterr()
    assert main(["eval", "logs", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert max(len(line) for line in out.splitlines()) <= 80
    assert "…" not in out
    assert "a.mcap" in out and "b.mcap" in out and "sudoku" in out


def test_csv_rows_of_each_result_shape():
    assert csv_rows({"rows": [{"a": 1}], "notes": ["x"]}) == [{"a": 1}]
    assert csv_rows({"scenarios": [{"id": "e"}]}) == [{"id": "e"}]
    assert csv_rows({"ok": True, "checks": [{"name": "python"}]}) == [{"name": "python"}]
    assert csv_rows([{"intent": "why"}]) == [{"intent": "why"}]
    assert csv_rows({"sessions": [{"path": "a"}], "pooled": [{"scenario": "s"}], "truncated": 0}) == [
        {"table": "session", "path": "a"}, {"table": "pooled", "scenario": "s"}]
    assert csv_rows({"scenario": "evacuation", "events": 3}) == [{"scenario": "evacuation", "events": 3}]
    text = to_csv({"rows": [{"value": 1.5, "method": "m", "list": [1, 2], "none": None}]})
    assert list(csv.reader(io.StringIO(text))) == [["method", "value", "list", "none"], ["m", "1.5", "[1, 2]", ""]]


def _commands(parser, prefix="coachbot"):
    yield prefix, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, child in action.choices.items():
                yield from _commands(child, f"{prefix} {name}")


def test_every_json_command_takes_csv():
    with_json = [(n, p) for n, p in _commands(build_parser())
                 if any("--json" in a.option_strings for a in p._actions)]
    assert len(with_json) >= 12
    for name, parser in with_json:
        assert any("--csv" in a.option_strings for a in parser._actions), name


def test_scenarios_csv(capsys):
    assert main(["scenarios", "--csv"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert rows[0]["id"] == "evacuation"
    assert "tutorial" in json.loads(rows[0]["domains"])


def test_csv_and_json_together_is_an_error(capsys):
    assert main(["scenarios", "--csv", "--json"]) == 2
    assert "--csv and --json" in capsys.readouterr().err


def test_generate_csv_holds_the_building(capsys):
    assert main(["generate", "evacuation", "--size", "12", "--rooms", "2", "--hallways", "3", "--exits", "1",
                 "--fires", "1", "--csv"]) == 0
    (row,) = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert row["height"] == "12" and row["toml"].startswith("#")


def test_pyproject_metadata():
    project = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert project["license"] == "MIT"  # an SPDX expression, not the deprecated table
    assert any(c.startswith("Intended Audience") for c in project["classifiers"])
    assert not any(c.startswith("License ::") for c in project["classifiers"])  # not with an SPDX license


def test_keys_follow_xdg_config_home(tmp_path, monkeypatch):
    from coachbot.tui.keys import keys_path

    monkeypatch.delenv("COACHBOT_KEYS", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "cfg"))
    assert keys_path() == tmp_path / "cfg" / "coachbot" / "keys.toml"
    monkeypatch.setenv("XDG_CONFIG_HOME", "relative/ignored")
    monkeypatch.setenv("HOME", str(tmp_path))
    assert keys_path() == tmp_path / ".config" / "coachbot" / "keys.toml"
    monkeypatch.delenv("XDG_CONFIG_HOME")
    assert keys_path() == tmp_path / ".config" / "coachbot" / "keys.toml"
    monkeypatch.setenv("COACHBOT_KEYS", str(tmp_path / "k.toml"))
    assert keys_path() == tmp_path / "k.toml"
