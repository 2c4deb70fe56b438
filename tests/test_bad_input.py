"""A bad-input probe as tests: bad input is one line naming the file (exit status 2), never a traceback,
a hang or an overwritten file.

Every case builds its damaged input in ``tmp_path`` (truncated, bit-flipped, non-UTF-8, huge numbers,
control characters, markup, FIFOs, existing outputs) and runs the CLI in this process through
:func:`coachbot.cli.main`; an exception escaping ``main`` fails the test, as a traceback would.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from coachbot.cli import main
from coachbot.paths import domains_dir
from coachbot.registry import SCENARIOS
from coachbot.session.reader import read_log
from coachbot.session.recorder import SessionRecorder

ROOT = Path(__file__).resolve().parent.parent
TRANSCRIPT = ROOT / "transcripts" / "treasure_maze_auto.toml"
ONE_FORMAT_PER_SCENARIO = sorted((sid, s.default_domain) for sid, s in SCENARIOS.items())


def run(capsys, *argv: str) -> tuple[int, str, str]:
    capsys.readouterr()
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def one_line(rc: int, err: str, names: str | Path) -> str:
    """rc 2, exactly one line on stderr, naming ``names`` (a file, or a flag)."""
    assert rc == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert str(names) in lines[0], (names, lines[0])
    return lines[0]


def domain_file(scenario: str) -> Path:
    s = SCENARIOS[scenario]
    return domains_dir() / s.id / f"{s.default_domain}.toml"


@pytest.fixture(scope="module")
def good_log(tmp_path_factory) -> Path:
    """A short real session log (the treasure transcript), written once for the module."""
    folder = tmp_path_factory.mktemp("logs")
    log = folder / "good.mcap"
    assert main(["replay", str(TRANSCRIPT), "--log", str(log)]) == 0
    assert read_log(log).complete
    return log


def rewrite(good: Path, target: Path, *, metadata=None, events=None, attachments=None) -> Path:
    """``good`` written again with its metadata, events or attachments replaced (framing intact)."""
    contents = read_log(good)
    meta = dict(contents.metadata["coachbot"]) if metadata is None else metadata
    with SessionRecorder(target, metadata=meta,
                         attachments=contents.attachments if attachments is None else attachments) as rec:
        for t, e in (contents.events if events is None else events):
            rec.write(e, t)
            rec.flush()
    return target


# --------------------------------------------------------------------------- non-UTF-8 and truncated domains
@pytest.mark.parametrize("scenario,name", ONE_FORMAT_PER_SCENARIO)
def test_non_utf8_domain_of_every_format_is_one_line(capsys, tmp_path, scenario, name):
    text = domain_file(scenario).read_bytes()
    bad = tmp_path / f"{name}.toml"
    bad.write_bytes(text[: len(text) // 2] + b"\xff\xfe" + text[len(text) // 2:])
    rc, _, err = run(capsys, "parse", "--scenario", str(bad), "hello")
    line = one_line(rc, err, bad)
    assert "not UTF-8" in line and ":" in line.split(str(bad), 1)[1]  # the line number follows the name


@pytest.mark.parametrize("scenario,name", ONE_FORMAT_PER_SCENARIO)
@pytest.mark.parametrize("fraction", [0.1, 0.5, 0.9])
def test_truncated_domain_of_every_format_is_accepted_or_one_line(capsys, tmp_path, scenario, name, fraction):
    text = domain_file(scenario).read_bytes()
    bad = tmp_path / f"{name}.toml"
    bad.write_bytes(text[: int(len(text) * fraction)])
    rc, _, err = run(capsys, "parse", "--scenario", str(bad), "hello")
    if rc != 0:
        one_line(rc, err, bad)


def test_deeply_nested_toml_is_one_line(capsys, tmp_path):
    bad = tmp_path / "nested.toml"
    bad.write_text("x = " + "[" * 100_000 + "]" * 100_000 + "\n", encoding="utf-8")
    rc, _, err = run(capsys, "parse", "--scenario", str(bad), "hello")
    one_line(rc, err, bad)


def test_a_huge_domain_file_is_refused_before_it_is_parsed(capsys, tmp_path):
    bad = tmp_path / "huge.toml"
    bad.write_bytes(b"# " + b"x" * (5 * 1024 * 1024) + b"\n")
    rc, _, err = run(capsys, "parse", "--scenario", str(bad), "hello")
    assert "at most" in one_line(rc, err, bad)


@pytest.mark.parametrize("key,value,limit", [
    ("max_steps", 10**18, "at most"),
    ("exploration_episodes", 10**18, "at most"),
    ("exploration_steps", 10**18, "at most"),
])
def test_huge_counts_in_a_building_are_refused_up_front(capsys, tmp_path, key, value, limit):
    text = domain_file("evacuation").read_text(encoding="utf-8")
    import re

    assert re.search(rf"^{key}\s*=", text, re.M), key
    bad = tmp_path / "building.toml"
    bad.write_text(re.sub(rf"^{key}\s*=.*$", f"{key} = {value}", text, flags=re.M), encoding="utf-8")
    rc, _, err = run(capsys, "parse", "--scenario", str(bad), "hello")
    line = one_line(rc, err, bad)
    assert key in line and limit in line


def test_a_2000_by_2000_map_is_refused_up_front(capsys, tmp_path):
    bad = tmp_path / "big.toml"
    assert main(["generate", "evacuation", "-o", str(bad)]) == 0
    text = bad.read_text(encoding="utf-8")
    import re

    row = "#" * 2000
    big = re.sub(r'terrain = """\n.*?"""', 'terrain = """\n' + "\n".join([row] * 2000) + '\n"""', text, flags=re.S)
    bad.write_text(big, encoding="utf-8")
    rc, _, err = run(capsys, "parse", "--scenario", str(bad), "hello")
    assert "at most 200x200" in one_line(rc, err, bad)


def test_drones_beyond_the_limit_are_refused(capsys, tmp_path):
    text = domain_file("treasure").read_text(encoding="utf-8")
    bad = tmp_path / "maze.toml"
    bad.write_text(text.replace("speed = 3", "speed = 100000", 1), encoding="utf-8")
    rc, _, err = run(capsys, "parse", "--scenario", str(bad), "hello")
    assert "drones.speed" in one_line(rc, err, bad)


# --------------------------------------------------------------------------- other text inputs
def test_non_utf8_transcript_is_one_line(capsys, tmp_path):
    bad = tmp_path / "t.toml"
    bad.write_bytes(TRANSCRIPT.read_bytes() + b"\n# \xc3\x28\n")
    rc, _, err = run(capsys, "replay", str(bad), "--log", str(tmp_path / "x.mcap"))
    one_line(rc, err, bad)
    assert not (tmp_path / "x.mcap").exists()


def test_non_utf8_keys_file_names_it(tmp_path):
    from coachbot.errors import DomainError
    from coachbot.tui.keys import load_keys

    bad = tmp_path / "keys.toml"
    bad.write_bytes(b"[keys]\nplay = \"\xff\"\n")
    with pytest.raises(DomainError, match="keys.toml:2: not UTF-8"):
        load_keys(bad)


def test_non_utf8_parse_file_is_one_line(capsys, tmp_path):
    bad = tmp_path / "phrases.txt"
    bad.write_bytes(b"go north\n\x80\x81\n")
    rc, _, err = run(capsys, "parse", "--file", str(bad))
    assert f"{bad}:2:" in one_line(rc, err, bad)


def test_non_utf8_explanations_is_one_line(capsys, tmp_path):
    bad = tmp_path / "expl.tsv"
    bad.write_bytes(b"handoff\tthe robot dropped it \xff\n")
    rc, _, err = run(capsys, "eval", "parsec", "--explanations", str(bad), "--trials", "1")
    one_line(rc, err, bad)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
@pytest.mark.parametrize("command", ["inspect", "eval", "parse"])
def test_a_fifo_is_refused_not_waited_on(capsys, tmp_path, command):
    fifo = tmp_path / "x.mcap"
    os.mkfifo(fifo)
    argv = {"inspect": ["inspect", str(fifo)], "eval": ["eval", str(fifo)], "parse": ["parse", "--file", str(fifo)]}
    rc, out, err = run(capsys, *argv[command])
    if command == "eval":  # eval lists the bad log in errors; with no readable log that is the error
        assert rc == 2 and "not a regular file" in err
    else:
        assert "not a regular file" in one_line(rc, err, fifo)


# --------------------------------------------------------------------------- chat lines
HUGE = "9" * 5000


@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
@pytest.mark.parametrize("text", [
    f"row {HUGE} column 2", f"stage red at {HUGE} 1", f"stage {HUGE}", f"cell {'9' * 1500} 1",
    f"stage red at 1 {'7' * 1500}", "stage ² at 1 1", "why \x1b]0;title\x07 north", "x" * 100_000,
])
def test_parse_never_crashes_on_a_chat_line(capsys, scenario, text):
    rc, out, err = run(capsys, "parse", "--scenario", scenario, "--json", text)
    assert rc == 0, err
    assert json.loads(out)["intent"]


def test_parse_file_gives_a_result_for_every_line(capsys, tmp_path):
    phrases = tmp_path / "p.txt"
    phrases.write_text("\n".join(["stage red at 1 1", f"stage {HUGE}", f"stage red at {HUGE} 1", "place"]),
                       encoding="utf-8")
    rc, out, err = run(capsys, "parse", "--scenario", "sudoku", "--file", str(phrases))
    assert rc == 0, err
    assert len(json.loads(out)) == 4


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.text(max_size=300) | st.from_regex(r"(stage|row|cell|why) [0-9 ,]{0,40}", fullmatch=True))
def test_the_parser_never_raises(text):
    from coachbot.dialogue.intents import Parser
    from coachbot.dialogue.vocabulary import load_vocabulary

    for scenario in ("sudoku", "evacuation", "treasure"):
        assert Parser(load_vocabulary(scenario)).parse(text).to_data()["intent"]


# --------------------------------------------------------------------------- damaged logs
@pytest.mark.parametrize("fraction", [0.05, 0.3, 0.5, 0.8, 0.99])
@pytest.mark.parametrize("command", ["inspect", "replay", "eval"])
def test_truncated_log_never_crashes(capsys, tmp_path, good_log, fraction, command):
    data = good_log.read_bytes()
    bad = tmp_path / "cut.mcap"
    bad.write_bytes(data[: int(len(data) * fraction)])
    rc, _, err = run(capsys, command, str(bad))
    assert rc in (0, 1, 2), err
    if rc == 2:
        one_line(rc, err, bad)


@pytest.mark.parametrize("offset", [0.02, 0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 0.97])
@pytest.mark.parametrize("command", ["inspect", "replay", "eval"])
def test_bit_flipped_log_never_crashes(capsys, tmp_path, good_log, offset, command):
    data = bytearray(good_log.read_bytes())
    data[int(len(data) * offset)] ^= 0x5A
    bad = tmp_path / "flip.mcap"
    bad.write_bytes(bytes(data))
    rc, _, err = run(capsys, command, str(bad))
    assert rc in (0, 1, 2), err
    if rc == 2:
        one_line(rc, err, bad)


def test_one_bad_message_costs_only_itself(tmp_path, good_log):
    """A message with intact framing but a damaged body: every other event is kept (it used to be 5 of 146)."""
    contents = read_log(good_log)
    events = contents.events
    bad = tmp_path / "bad.mcap"
    rewrite(good_log, bad)
    data = bytearray(bad.read_bytes())
    with SessionRecorder(tmp_path / "plain.mcap", metadata=dict(contents.metadata["coachbot"]),
                         attachments=contents.attachments, chunked=False) as rec:
        for t, e in events:
            rec.write(e, t)
    plain = tmp_path / "plain.mcap"
    data = bytearray(plain.read_bytes())
    body = events[5][1].to_json()
    at = data.index(body)
    data[at] = ord("!")  # the JSON body no longer parses; its record's length is untouched
    plain.write_bytes(bytes(data))
    log = read_log(plain)
    assert len(log.events) == len(events) - 1
    assert "skipped 1 damaged record" in log.error and "JSON" in log.error


def test_flipped_length_byte_is_named_as_damage(tmp_path, good_log):
    contents = read_log(good_log)
    plain = tmp_path / "plain.mcap"
    with SessionRecorder(plain, metadata=dict(contents.metadata["coachbot"]), attachments=contents.attachments,
                         chunked=False) as rec:
        for t, e in contents.events:
            rec.write(e, t)
    data = bytearray(plain.read_bytes())
    at = data.index(contents.events[3][1].to_json()) - 22 - 9
    data[at + 8] ^= 0x01  # the length's top byte
    plain.write_bytes(bytes(data))
    log = read_log(plain)
    assert "damaged length field" in log.error and "runs to byte" not in log.error
    assert log.events == contents.events[:3]


def test_damaged_attachment_is_reported_as_damaged(capsys, tmp_path, good_log):
    data = bytearray(good_log.read_bytes())
    domain = read_log(good_log).attachments["domain.toml"]
    at = data.index(domain[:40])
    data[at + 10] ^= 0x20  # still UTF-8, but the attachment's CRC no longer matches
    bad = tmp_path / "att.mcap"
    bad.write_bytes(bytes(data))
    rc, _, err = run(capsys, "replay", str(bad))
    line = one_line(rc, err, bad)
    assert "damaged" in line and "not attached" not in line


def test_non_utf8_attached_domain_is_one_line(capsys, tmp_path, good_log):
    bad = rewrite(good_log, tmp_path / "latin.mcap", attachments={"domain.toml": b"# caf\xe9\n"})
    rc, _, err = run(capsys, "replay", str(bad))
    assert "not UTF-8" in one_line(rc, err, bad)


@pytest.mark.parametrize("seed", ["abc", "9" * 5000, "-1", "", "1e9", "٣"])
def test_bad_seed_metadata_never_crashes(capsys, tmp_path, good_log, seed):
    meta = {**read_log(good_log).metadata["coachbot"], "seed": seed}
    bad = rewrite(good_log, tmp_path / "seed.mcap", metadata=meta)
    rc, _, err = run(capsys, "replay", str(bad))
    assert "seed" in one_line(rc, err, bad)
    rc, _, err = run(capsys, "inspect", str(bad))
    assert rc == 0, err
    # eval DIR lists the bad log in errors and evaluates the good one
    folder = tmp_path / "dir"
    folder.mkdir()
    (folder / "good.mcap").write_bytes(good_log.read_bytes())
    (folder / "seed.mcap").write_bytes(bad.read_bytes())
    rc, out, err = run(capsys, "eval", str(folder), "--json")
    assert rc == 0, err
    result = json.loads(out)
    assert len(result["sessions"]) + len(result["errors"]) == 2 and result["sessions"]


def _damage_events(good_log: Path, how: str):
    from coachbot.session.events import Event

    out = []
    for t, e in read_log(good_log).events:
        if how == "no_text" and e.kind == "coach_utterance":
            e = Event(e.kind, e.turn, {k: v for k, v in e.data.items() if k != "text"})
        elif how == "empty_end" and e.kind == "episode_end":
            e = Event(e.kind, e.turn, {})
        elif how == "bogus_turn" and e.kind == "user_turn":
            e = Event(e.kind, e.turn, {**e.data, "kind": "bogus"})
        elif how == "text_not_string" and e.kind == "user_turn":
            e = Event(e.kind, e.turn, {"kind": "say", "text": {"a": 1}})
        out.append((t, e))
    return out


@pytest.mark.parametrize("how", ["no_text", "empty_end", "bogus_turn", "text_not_string"])
@pytest.mark.parametrize("command", ["inspect", "inspect_turn", "replay", "eval"])
def test_damaged_events_never_crash(capsys, tmp_path, good_log, how, command):
    bad = rewrite(good_log, tmp_path / f"{how}.mcap", events=_damage_events(good_log, how))
    argv = {"inspect": ["inspect", str(bad)], "inspect_turn": ["inspect", str(bad), "--turn", "1"],
            "replay": ["replay", str(bad)], "eval": ["eval", str(bad)]}[command]
    rc, _, err = run(capsys, *argv)
    assert rc in (0, 1, 2), err
    if rc == 2:
        one_line(rc, err, bad)


# --------------------------------------------------------------------------- the terminal is protected
def test_inspect_prints_no_escape_sequences_and_no_markup(capsys, tmp_path, good_log):
    from coachbot.session.events import Event

    events = [(t, Event(e.kind, e.turn, {**e.data, "text": "\x1b]0;pwned\x07\x1b[2J\x1b[5mblink [bold]x[/bold]"})
               if e.kind == "coach_utterance" else e) for t, e in read_log(good_log).events]
    meta = {**read_log(good_log).metadata["coachbot"], "condition": "[/x] \x1b[31m"}
    (tmp_path / "a[").mkdir()
    for name in ("x[bold red]y.mcap", "a[/b].mcap"):
        bad = rewrite(good_log, tmp_path / name, metadata=meta, events=events)
        for argv in (["inspect", str(bad)], ["inspect", str(bad), "--turn", "0"], ["inspect", str(bad), "--turn", "1"]):
            rc, out, err = run(capsys, *argv)
            assert rc == 0, err
            assert "\x1b" not in out and "\x07" not in out
            assert name in out  # the name as it is, markup not interpreted
        assert "[/x]" in run(capsys, "inspect", str(bad))[1]
        rc, out, err = run(capsys, "eval", str(bad))  # eval's tables and notes too
        assert rc == 0, err
        assert "\x1b" not in out and "[/x]" in out


# --------------------------------------------------------------------------- nothing is overwritten
@pytest.mark.parametrize("flag", ["--html", "--svg"])
def test_eval_report_never_overwrites(capsys, tmp_path, good_log, flag):
    existing = tmp_path / "report.out"
    existing.write_text("keep me", encoding="utf-8")
    rc, _, err = run(capsys, "eval", str(good_log), flag, str(existing))
    assert "--overwrite" in one_line(rc, err, existing)
    assert existing.read_text(encoding="utf-8") == "keep me"
    log_copy = tmp_path / "log.mcap"
    log_copy.write_bytes(good_log.read_bytes())
    rc, _, err = run(capsys, "eval", str(log_copy), flag, str(log_copy), "--overwrite")
    one_line(rc, err, log_copy)
    assert log_copy.read_bytes() == good_log.read_bytes()
    rc, _, err = run(capsys, "eval", str(good_log), flag, str(existing), "--overwrite")
    assert rc == 0, err and existing.read_text(encoding="utf-8") != "keep me"


def test_generate_never_overwrites(capsys, tmp_path):
    existing = tmp_path / "b.toml"
    existing.write_text("keep me", encoding="utf-8")
    rc, _, err = run(capsys, "generate", "evacuation", "-o", str(existing))
    one_line(rc, err, existing)
    assert existing.read_text(encoding="utf-8") == "keep me"
    assert main(["generate", "evacuation", "-o", str(existing), "--overwrite"]) == 0
    assert existing.read_text(encoding="utf-8") != "keep me"


def test_update_of_a_diverging_transcript_keeps_every_turn(capsys, tmp_path):
    from coachbot.session.transcript import load_transcript

    original = load_transcript(TRANSCRIPT)
    text = TRANSCRIPT.read_text(encoding="utf-8")
    first = original.start[0] if original.start else None
    t = tmp_path / "t.toml"
    if first:
        t.write_text(text.replace(json.dumps(first), json.dumps("a line the coach never says"), 1), encoding="utf-8")
    else:
        t.write_text(text, encoding="utf-8")
    assert len(load_transcript(t).turns) == len(original.turns)
    rc, out, err = run(capsys, "replay", str(t), "--check", "--update", "--log", str(tmp_path / "u.mcap"))
    assert rc == 0, err
    updated = load_transcript(t)
    assert len(updated.turns) == len(original.turns)
    assert "kept" in out
    rc, _, err = run(capsys, "replay", str(t), "--check", "--log", str(tmp_path / "v.mcap"))
    assert rc == 0, err


# --------------------------------------------------------------------------- log paths and signals
@pytest.mark.parametrize("log", ["", "existing.mcap/x.mcap", "a" * 300 + ".mcap"])
def test_bad_log_paths_are_one_line(capsys, tmp_path, monkeypatch, log):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "existing.mcap").write_bytes(b"keep")
    rc, _, err = run(capsys, "replay", str(TRANSCRIPT), "--log", log)
    one_line(rc, err, "--log")
    assert (tmp_path / "existing.mcap").read_bytes() == b"keep"
    assert not (tmp_path / "logs").exists()


@pytest.mark.parametrize("argv", [
    ["generate", "evacuation", "--size", "99999999999999999999"],
    ["generate", "evacuation", "--size", "9" * 5000],
    ["generate", "evacuation", "--size", "2000"],
    ["generate", "evacuation", "--fires", "99999999"],
    ["play", "--seed", "9" * 5000, "--headless"],
])
def test_huge_numbers_on_the_command_line_are_one_line(capsys, argv):
    rc, _, err = run(capsys, *argv)
    assert rc == 2 and len(err.strip().splitlines()) == 1 and len(err) < 400, err


@pytest.mark.skipif(not hasattr(signal, "SIGHUP"), reason="POSIX signals")
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP])
def test_sigterm_and_sighup_close_the_log(tmp_path, signum):
    """A signal mid-session unwinds like Ctrl-C: the log gets its summary and footer."""
    log = tmp_path / "s.mcap"
    script = (
        "import os, signal, sys\n"
        "from coachbot.cli import close_logs_on_signals, Terminated\n"
        "from coachbot.registry import open_scenario\n"
        "from coachbot.session.runner import SessionRunner\n"
        "from coachbot.session.turns import UserTurn\n"
        "close_logs_on_signals()\n"
        "try:\n"
        f"    with SessionRunner(open_scenario('treasure', seed=0), {str(log)!r}) as r:\n"
        "        r.start(); r.step(UserTurn.tick())\n"
        f"        os.kill(os.getpid(), {int(signum)})\n"
        "        r.step(UserTurn.tick())\n"
        "except Terminated as exc:\n"
        "    sys.exit(128 + exc.signum)\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, check=False)
    assert out.returncode == 128 + int(signum), out.stderr
    contents = read_log(log)
    assert contents.complete, contents.error
    assert any(e.kind == "user_turn" for _, e in contents.events)


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
def test_a_full_disk_is_one_line_and_keeps_what_was_flushed(capsys, tmp_path, good_log, monkeypatch):
    """Writes that fail with ENOSPC: a LogError naming the log, never a traceback (via a file on /dev/full)."""
    from coachbot.errors import LogError

    full = tmp_path / "full.mcap"
    os.symlink("/dev/full", full)
    with pytest.raises(LogError, match="not a regular file"):  # --overwrite never unlinks a device
        SessionRecorder(full, metadata={"scenario": "x"}, overwrite=True)
    rec = SessionRecorder(tmp_path / "ok.mcap", metadata={"scenario": "x"})
    full_fd = os.open("/dev/full", os.O_WRONLY)
    os.dup2(full_fd, rec._file.fileno())  # the disk fills up mid-session: every later write is ENOSPC
    os.close(full_fd)
    from coachbot.session.events import Event

    rec.write(Event("coach_utterance", 1, {"text": "x" * 100_000}), 1)
    with pytest.raises(LogError, match="ok.mcap: cannot write the session log: No space left on device"):
        rec.flush()
    rec.close()  # already closed by the failure: no second error
    assert rec.closed
    assert read_log(tmp_path / "ok.mcap").metadata["coachbot"] == {"scenario": "x"}  # what was flushed stays


# --------------------------------------------------------------------------- hypothesis: every loader
@pytest.mark.parametrize("scenario,name", ONE_FORMAT_PER_SCENARIO)
def test_random_damage_to_every_domain_format_is_accepted_or_one_line(tmp_path, scenario, name):
    """Byte flips, inserted bytes and truncations at random offsets: success, or one line naming the file."""
    import contextlib
    import io

    original = domain_file(scenario).read_bytes()
    bad = tmp_path / f"{name}.toml"

    @settings(max_examples=25, deadline=None, derandomize=True)
    @given(data=st.data())
    def check(data):
        raw = bytearray(original)
        for _ in range(data.draw(st.integers(1, 3))):
            at = data.draw(st.integers(0, len(raw) - 1))
            how = data.draw(st.sampled_from(["flip", "insert", "cut"]))
            if how == "flip":
                raw[at] ^= data.draw(st.integers(1, 255))
            elif how == "insert":
                raw[at:at] = data.draw(st.binary(min_size=1, max_size=8))
            else:
                del raw[at:]
                break
        bad.write_bytes(bytes(raw))
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            rc = main(["parse", "--scenario", str(bad), "hello"])
        assert rc in (0, 2), err.getvalue()
        if rc == 2:
            lines = err.getvalue().strip().splitlines()
            assert len(lines) == 1 and str(bad) in lines[0], err.getvalue()

    check()
