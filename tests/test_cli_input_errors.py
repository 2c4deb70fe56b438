"""Bad command-line input: one-line errors naming the flag or file, exit status 2, and logs never lost."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from coachbot.cli import main
from coachbot.evaluate.logs import evaluate_log
from coachbot.tui.inspector import summary

ROOT = Path(__file__).resolve().parent.parent
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "coachbot", *args], capture_output=True, text=True, env=ENV,
                          cwd=ROOT, timeout=120, check=False)


def _one_line_error(out: subprocess.CompletedProcess) -> str:
    assert out.returncode == 2, (out.returncode, out.stderr)
    assert "Traceback" not in out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    return lines[0]


# --------------------------------------------------------------------------- 1: flag values
@pytest.mark.parametrize("argv,flag,expected", [
    (["play", "sudoku", "--seed", "-1", "--headless"], "--seed", "0 or more, got -1"),
    (["parsec", "handoff", "--explanation", "x", "--seed", "-1"], "--seed", "0 or more, got -1"),
    (["generate", "evacuation", "--seed", "-5"], "--seed", "0 or more, got -5"),
    (["generate", "evacuation", "--size", "2"], "--size", "7 or more, got 2"),
    (["generate", "evacuation", "--exits", "0"], "--exits", "1 or more, got 0"),
    (["generate", "evacuation", "--fires", "-1"], "--fires", "0 or more, got -1"),
    (["study", "rare", "--participants", "0"], "--participants", "1 or more, got 0"),
    (["inspect", "x.mcap", "--turn", "-2"], "--turn", "0 or more, got -2"),
    (["play", "--seed", "ten"], "--seed", "got 'ten'"),
])
def test_bad_flag_values_are_one_line_errors(argv, flag, expected):
    line = _one_line_error(_cli(*argv))
    assert f"argument {flag}: expected" in line and expected in line and f"coachbot {argv[0]} --help" in line


def test_main_returns_2_for_a_bad_flag_instead_of_exiting(capsys):
    assert main(["play", "--headless", "--seed", "-1"]) == 2
    assert "argument --seed: expected a whole number, 0 or more, got -1" in capsys.readouterr().err
    assert main(["--version"]) == 0


def test_generator_limits_are_clear_errors(capsys):
    assert main(["generate", "evacuation", "--size", "10", "--rooms", "500"]) == 2
    assert "cannot fit 500 rooms in a 10x10 building" in capsys.readouterr().err


def test_log_that_is_a_folder_is_a_clear_error(tmp_path):
    line = _one_line_error(_cli("play", "sudoku", "--headless", "--log", str(tmp_path)))
    assert line == f"coachbot: error: --log {tmp_path}: is a folder; expected a file path for the session log, " \
                   f"e.g. {tmp_path / 'session.mcap'}"


# --------------------------------------------------------------------------- 2: never overwrite a log
def test_play_refuses_to_overwrite_a_log_unless_asked(tmp_path, capsys):
    log = tmp_path / "s.mcap"
    assert main(["play", "two-rewards", "--headless", "--log", str(log)]) == 0
    before = log.read_bytes()
    capsys.readouterr()
    assert main(["play", "two-rewards", "--headless", "--seed", "3", "--log", str(log)]) == 2
    err = capsys.readouterr().err
    assert f"--log {log}: a file is already there; refusing to overwrite it" in err and "--overwrite" in err
    assert log.read_bytes() == before
    assert main(["play", "two-rewards", "--headless", "--seed", "3", "--log", str(log), "--overwrite"]) == 0
    assert log.read_bytes() != before and evaluate_log(log)["seed"] == 3


def test_replay_transcript_refuses_to_overwrite_its_log(tmp_path, capsys):
    transcript = next(iter(sorted((ROOT / "transcripts").glob("*.toml"))))
    log = tmp_path / "t.mcap"
    log.write_bytes(b"precious")
    assert main(["replay", str(transcript), "--log", str(log)]) == 2
    assert "refusing to overwrite" in capsys.readouterr().err and log.read_bytes() == b"precious"


def test_recorder_never_overwrites_by_default(tmp_path):
    from coachbot.errors import LogError
    from coachbot.session.recorder import SessionRecorder

    log = tmp_path / "r.mcap"
    log.write_bytes(b"precious")
    with pytest.raises(LogError, match="refusing to overwrite"):
        SessionRecorder(log, metadata={})
    assert log.read_bytes() == b"precious"
    SessionRecorder(log, metadata={}, overwrite=True).close()
    assert log.read_bytes() != b"precious"


def test_study_refuses_a_logs_folder_that_holds_logs(tmp_path, capsys):
    (tmp_path / "old.mcap").write_bytes(b"precious")
    assert main(["study", "rare", "--participants", "1", "--workers", "1", "--logs", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"--logs {tmp_path}: already holds 1 session log(s) (e.g. old.mcap)" in err and "--overwrite" in err
    assert (tmp_path / "old.mcap").read_bytes() == b"precious"
    assert main(["study", "rare", "--participants", "1", "--workers", "1", "--logs", str(tmp_path),
                 "--overwrite", "--json"]) == 0
    assert not (tmp_path / "old.mcap").exists() and len(list(tmp_path.glob("*.mcap"))) == 3


# --------------------------------------------------------------------------- 3: eval
def test_eval_of_a_missing_or_unreadable_log_is_an_error(tmp_path):
    line = _one_line_error(_cli("eval", str(tmp_path / "nonexist.mcap")))
    assert line == f"coachbot: error: {tmp_path / 'nonexist.mcap'}: no such file or folder " \
                   "(expected a .mcap session log, or a folder of them)"
    assert _one_line_error(_cli("eval", str(tmp_path))).endswith("no .mcap session logs in this folder")
    (tmp_path / "junk.mcap").write_bytes(b"junk")
    line = _one_line_error(_cli("eval", str(tmp_path / "junk.mcap"), "--json"))
    assert line.endswith("no session log could be read: " f"{tmp_path / 'junk.mcap'}: not an MCAP file (bad magic bytes)")


@pytest.mark.parametrize("scenario", ["navigation", "fire-rescue", "cleaning"])
def test_eval_counts_spoken_spear_updates(scenario, tmp_path, capsys):
    log = tmp_path / f"{scenario}.mcap"
    assert main(["play", scenario, "--headless", "--log", str(log)]) == 0
    from coachbot.session.reader import read_events

    spoken = sum(1 for e in read_events(log) if e.kind == "decision" and e.data.get("speak"))
    assert spoken >= 1
    capsys.readouterr()
    assert main(["eval", str(log), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["sessions"][0]["updates_spoken"] == spoken and out["pooled"][0]["updates_spoken"] == spoken
    assert main(["eval", str(log)]) == 0
    tables = capsys.readouterr().out
    assert tables.count("updates") == 2  # a column of the sessions table and of the pooled one


# --------------------------------------------------------------------------- 5: log tool messages
def test_inspect_turn_of_a_log_without_events(tmp_path, capsys):
    log = tmp_path / "d.mcap"
    assert main(["play", "two-rewards", "--headless", "--log", str(log)]) == 0
    (tmp_path / "tiny.mcap").write_bytes(log.read_bytes()[:100])
    capsys.readouterr()
    assert main(["inspect", str(tmp_path / "tiny.mcap"), "--turn", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert "None" not in err and "no turn 0 in this log (it holds no events; truncated: the log breaks off at byte" in err
    assert "past the end of the 100-byte file)" in err
    assert main(["inspect", str(log), "--turn", "999"]) == 2
    assert "no turn 999 in this log (turns 0-" in capsys.readouterr().err


def test_replay_of_a_truncated_log_counts_in_the_singular(tmp_path, capsys):
    from coachbot.session.reader import read_log

    log = tmp_path / "d.mcap"
    assert main(["play", "two-rewards", "--headless", "--log", str(log)]) == 0
    data = log.read_bytes()
    cut = tmp_path / "cut.mcap"
    for size in range(200, len(data), 50):  # the shortest prefix that holds exactly one user turn
        cut.write_bytes(data[:size])
        if sum(e.kind == "user_turn" for _, e in read_log(cut).events) == 1:
            break
    capsys.readouterr()
    assert main(["replay", str(cut)]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "from 1 user turn" in out and "1 user turns" not in out
    assert "truncated: the log breaks off at byte" in out and "log is truncated: truncated" not in out


def test_inspector_shows_a_dash_for_a_missing_objective():
    text = summary({"case": 0, "targets": 0})
    assert "None" not in text and "objective \u2014" in text
