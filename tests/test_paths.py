"""Where coachbot finds its data (coachbot.paths), ``--domains``, and missing data as one-line errors."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from coachbot import doctor, paths
from coachbot.cli import main

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture
def clean_env(monkeypatch):
    """No data overrides; whatever a test (or --domains) sets is undone afterwards."""
    for name in (paths.HOME_ENV, paths.DOMAINS_ENV):
        monkeypatch.setenv(name, "recorded")  # so that monkeypatch restores the original (even unset) at the end
        monkeypatch.delenv(name)
    monkeypatch.setenv("COACHBOT_LOG_DIR", "logs-test-paths-unused")
    return monkeypatch


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    return err


def test_the_checkout_is_the_data_root(clean_env):
    assert paths.data_source() == ("checkout", REPO)
    assert paths.domains_dir() == REPO / "domains"
    assert paths.data_problems() == []
    assert paths.stylesheet().is_file()


def test_the_dialogue_list_matches_the_folder():
    assert set(paths.dialogue_names()) == {p.stem for p in (REPO / "dialogues").glob("*.toml")}


@pytest.mark.parametrize("argv", [["play", "--headless"], ["play", "tabletop", "--headless"], ["parse", "why?"],
                                  ["scenarios"], ["study", "rare", "--participants", "1", "--workers", "1"]])
def test_missing_data_is_one_line_and_exit_2(clean_env, tmp_path, capsys, argv):
    clean_env.setenv(paths.HOME_ENV, str(tmp_path / "nowhere"))
    assert main(argv) == 2
    line = _one_line(capsys)
    assert line.startswith("coachbot: error: ") and str(tmp_path / "nowhere") in line


def test_a_missing_default_domain_names_the_file_and_doctor(clean_env, tmp_path, capsys):
    home = tmp_path / "data"
    for folder in ("domains", "dialogues", "transcripts"):
        shutil.copytree(REPO / folder, home / folder)
    (home / "domains" / "evacuation" / "tutorial.toml").unlink()
    (home / "dialogues" / "tui.toml").unlink()
    clean_env.setenv(paths.HOME_ENV, str(home))
    assert main(["play", "--headless"]) == 2
    line = _one_line(capsys)
    assert "evacuation/tutorial.toml" in line and "coachbot doctor" in line
    check = doctor.check_data()
    assert not check.ok
    assert "tutorial.toml" in check.detail and "1 more" in check.detail
    assert "COACHBOT_HOME" in check.fix


def test_doctor_reports_where_the_data_is(clean_env):
    check = doctor.check_data()
    assert check.ok and check.detail.startswith(f"checkout: {REPO}")


def test_domains_option_points_at_a_users_folder(clean_env, tmp_path, capsys):
    mine = tmp_path / "mine"
    (mine / "evacuation").mkdir(parents=True)
    shutil.copy(REPO / "domains" / "evacuation" / "tutorial.toml", mine / "evacuation" / "tutorial.toml")
    shutil.copy(REPO / "domains" / "evacuation" / "office.toml", mine / "evacuation" / "my_office.toml")
    assert main(["scenarios", "--domains", str(mine), "--json"]) == 0
    import json

    rows = {r["id"]: r for r in json.loads(capsys.readouterr().out)["scenarios"]}
    assert rows["evacuation"]["domains"] == ["my_office", "tutorial"]
    assert rows["sudoku"]["domains"] == []
    # before the command name too
    assert main(["--domains", str(mine), "play", "evacuation:my_office", "--headless", "--json",
                 "--log", str(tmp_path / "o.mcap")]) == 0
    assert json.loads(capsys.readouterr().out.splitlines()[-1])["scenario"] == "evacuation"


def test_domains_option_must_be_a_folder(clean_env, tmp_path, capsys):
    assert main(["scenarios", "--domains", str(tmp_path / "nope")]) == 2
    assert "--domains" in _one_line(capsys)


def test_shipped_files_are_found_from_any_folder(clean_env, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert paths.shipped("transcripts/navigation_questions.toml") == REPO / "transcripts" / "navigation_questions.toml"
    assert paths.shipped("navigation_questions", "transcripts") == REPO / "transcripts" / "navigation_questions.toml"
    assert paths.shipped("domains/tabletop/explanations.tsv") == REPO / "domains" / "tabletop" / "explanations.tsv"
    assert paths.shipped("nothing.toml", "transcripts") == Path("nothing.toml")
    (tmp_path / "here.toml").write_text("", encoding="utf-8")
    assert paths.shipped("here.toml", "transcripts") == Path("here.toml")
