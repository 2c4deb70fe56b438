"""Session logs are chunked and indexed, carry Foxglove's own types, survive kill -9, recover.

Every log here is a real replayed transcript. Each is read three ways and the counts compared: a
sequential scan (coachbot's tolerant reader and mcap's StreamReader), ``mcap``'s Python indexed
reader through the summary and its chunk and message indexes, and the TypeScript reference
library's ``McapIndexedReader`` (``@mcap/core``, which Foxglove uses), run under node.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import textwrap
import threading
from collections import Counter
from pathlib import Path

import jsonschema
import pytest
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Chunk, MessageIndex
from mcap.stream_reader import StreamReader, breakup_chunk

from coachbot.cli import main
from coachbot.paths import domains_dir, transcripts_dir
from coachbot.session import foxglove
from coachbot.session.runner import SessionRunner, portable_domain_path
from coachbot.session.reader import read_log
from coachbot.session.recover import recover_log
from coachbot.session.replay import replay_log, run_transcript
from coachbot.session.transcript import load_transcript

REPO = Path(__file__).resolve().parents[1]
SCHEMAS = REPO / "coachbot" / "session" / "schemas"
#: The grid scenarios' transcripts (evacuation, minesweeper and sudoku).
TRANSCRIPTS = {
    "evacuation": "evacuation_tutorial_warning.toml",
    "minesweeper": "minesweeper_field_a.toml",
    "sudoku": "sudoku_play_row.toml",
    "navigation": "navigation_red_cells.toml",
    "fire-rescue": "fire_rescue_three_floors.toml",
    "treasure": "treasure_maze_auto.toml",
}
T0 = 1_750_000_000_000_000_000
#: Pinned: the versions these tests were written against.
NPM_PACKAGES = ["@mcap/core@2.2.2", "@mcap/support@1.1.0"]


class StepClock:
    """A session clock that moves 1.5 ms per reading."""

    def __init__(self) -> None:
        self.readings: list[int] = []

    def __call__(self) -> int:
        t = T0 + 1_500_000 * len(self.readings)
        self.readings.append(t)
        return t


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, StepClock, int]]:
    """scenario -> (log, its clock, turns played) for each transcript, replayed into a log."""
    folder = tmp_path_factory.mktemp("logs")
    out = {}
    for scenario, name in TRANSCRIPTS.items():
        path, clock = folder / f"{scenario}.mcap", StepClock()
        results = list(run_transcript(load_transcript(transcripts_dir() / name), path, clock=clock))
        assert all(r.ok for r in results), name
        out[scenario] = (path, clock, len(clock.readings) - 2)  # readings: the start time, start(), each step
    return out


def scan_counts(path: Path) -> Counter:
    """Messages per topic, read sequentially (no index) with mcap's StreamReader."""
    counts: Counter = Counter()
    channels = {}
    with open(path, "rb") as f:
        for record in StreamReader(f, validate_crcs=True).records:
            if type(record).__name__ == "Channel":
                channels[record.id] = record.topic
            elif type(record).__name__ == "Message":
                counts[channels[record.channel_id]] += 1
    return counts


def indexed_counts(path: Path) -> tuple[Counter, object]:
    """Messages per topic through the summary (mcap's seeking reader), and the summary."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.chunk_indexes, f"{path}: no summary or no chunk indexes"
        counts = Counter(channel.topic for _, channel, _ in reader.iter_messages())
    return counts, summary


def message_index_counts(path: Path, summary) -> Counter:
    """Messages per topic by the MessageIndex records each chunk index points at, each checked in its chunk."""
    data = path.read_bytes()
    counts: Counter = Counter()
    for ci in summary.chunk_indexes:
        assert data[ci.chunk_start_offset] == 0x06  # a Chunk record
        chunk = Chunk.read(ReadDataStream(_Bytes(data[ci.chunk_start_offset + 9: ci.chunk_start_offset + ci.chunk_length])))
        inner = [r for r in breakup_chunk(chunk, validate_crc=True) if type(r).__name__ == "Message"]
        assert ci.message_index_offsets, "a chunk without message indexes"
        indexed = 0
        for channel_id, offset in ci.message_index_offsets.items():
            assert data[offset] == 0x07  # a MessageIndex record
            (length,) = struct.unpack_from("<Q", data, offset + 1)
            index = MessageIndex.read(ReadDataStream(_Bytes(data[offset + 9: offset + 9 + length])))
            assert index.channel_id == channel_id
            counts[summary.channels[channel_id].topic] += len(index.records)
            indexed += len(index.records)
            for log_time, _ in index.records:
                assert ci.message_start_time <= log_time <= ci.message_end_time
        assert indexed == len(inner)
    return counts


class _Bytes:
    def __init__(self, data: bytes):
        import io

        self._io = io.BytesIO(data)

    def read(self, n: int) -> bytes:
        return self._io.read(n)


# --------------------------------------------------------------------------- indexed, Python


@pytest.mark.parametrize("scenario", ["evacuation", "minesweeper", "sudoku"])
def test_replayed_sessions_read_fully_through_their_indexes(logs, scenario: str) -> None:
    path, _, turns = logs[scenario]
    scanned = scan_counts(path)
    indexed, summary = indexed_counts(path)
    assert indexed == scanned and sum(scanned.values()) > 0
    assert message_index_counts(path, summary) == scanned
    stats = summary.statistics
    assert stats.message_count == sum(scanned.values())
    assert {summary.channels[c].topic: n for c, n in stats.channel_message_counts.items()} == dict(scanned)
    assert stats.chunk_count == len(summary.chunk_indexes) == turns + 1  # one chunk per turn, and the start
    assert stats.schema_count == len(summary.schemas) and stats.channel_count == len(summary.channels)
    assert len(summary.attachment_indexes) == 1 and len(summary.metadata_indexes) == 1
    events = read_log(path)
    assert events.complete and events.error is None
    assert len(events.events) == sum(n for t, n in scanned.items() if t.startswith("/coachbot/"))
    assert {"/dialogue", "/world"} <= set(scanned)


def test_replay_still_identical_and_foxglove_topics_are_not_events(logs) -> None:
    for scenario, (path, _, _) in logs.items():
        report = replay_log(path)
        assert report.identical, (scenario, report.first_difference)
        assert all(not e.kind.startswith("/") for _, e in read_log(path).events)


# --------------------------------------------------------------------------- indexed, TypeScript


def _npm_dir() -> Path:
    venv = REPO / ".venv"
    base = venv if venv.is_dir() else Path(tempfile.gettempdir())
    return base / "coachbot-node" / "mcap-core-2.2.2"


@pytest.fixture(scope="module")
def node_reader() -> tuple[list[str], dict[str, str]]:
    """The command that counts messages with @mcap/core's McapIndexedReader (installed once, cached)."""
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip("node and npm are needed to check logs with the TypeScript reader (@mcap/core)")
    prefix = _npm_dir()
    modules = prefix / "node_modules"
    if not (modules / "@mcap" / "core" / "package.json").is_file() or not (modules / "@mcap" / "support").is_dir():
        prefix.mkdir(parents=True, exist_ok=True)
        done = subprocess.run([npm, "install", "--prefix", str(prefix), "--no-audit", "--no-fund", "--loglevel=error",
                               *NPM_PACKAGES], capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, f"npm install {' '.join(NPM_PACKAGES)} failed:\n{done.stderr[-2000:]}"
    return [node, str(REPO / "tests" / "js" / "mcap_counts.cjs")], {**os.environ, "NODE_PATH": str(modules)}


def ts_counts(node_reader, *paths: Path) -> list[dict]:
    command, env = node_reader
    done = subprocess.run([*command, *map(str, paths)], capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr
    return [json.loads(line) for line in done.stdout.splitlines()]


def test_typescript_indexed_reader_reads_every_message(logs, node_reader) -> None:
    paths = [p for p, _, _ in logs.values()]
    for (scenario, (path, _, turns)), got in zip(logs.items(), ts_counts(node_reader, *paths)):
        scanned = scan_counts(path)
        assert got["indexed_error"] is None and got["scan_error"] is None, (scenario, got)
        assert got["indexed"] == dict(scanned), scenario
        assert got["scan"] == dict(scanned), scenario
        assert got["chunks"] == turns + 1 and got["message_indexes"] > 0
        assert got["statistics"]["message_count"] == sum(scanned.values())
        assert got["schemas"]["/dialogue"] == "foxglove.Log" and got["schemas"]["/world"] == "foxglove.Grid"
        assert got["attachments"] == ["domain.toml"]
        (meta,) = got["metadata"]
        assert meta["name"] == "coachbot" and not os.path.isabs(meta["metadata"]["domain"])


# --------------------------------------------------------------------------- Foxglove's schemas


def _messages(path: Path, topic: str) -> list[tuple[object, object, dict]]:
    with open(path, "rb") as f:
        reader = make_reader(f)
        return [(schema, message, json.loads(message.data))
                for schema, channel, message in reader.iter_messages(topics=[topic])]


def _validator(name: str):
    schema = json.loads((SCHEMAS / f"{name}.json").read_text())
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema)


def test_vendored_schemas_are_foxgloves() -> None:
    for name, required in (("foxglove.Log", {"timestamp", "level", "message", "name", "file", "line"}),
                           ("foxglove.Grid", {"timestamp", "frame_id", "pose", "column_count", "cell_size",
                                              "row_stride", "cell_stride", "fields", "data"})):
        schema = json.loads((SCHEMAS / f"{name}.json").read_text())
        assert schema["title"] == name and set(schema["required"]) == required
        assert json.loads(foxglove.schema_bytes(name)) == schema


def test_dialogue_is_foxglove_log_of_every_line_said(logs) -> None:
    validator = _validator("foxglove.Log")
    for scenario, (path, _, _) in logs.items():
        messages = _messages(path, foxglove.LOG_TOPIC)
        said = foxglove.dialogue_lines(e for _, e in read_log(path).events)
        assert len(messages) == len(said) > 0, scenario
        assert {who for who, _ in said} >= {"coach"}
        for (schema, message, body), (who, text) in zip(messages, said):
            assert schema.name == "foxglove.Log" and schema.encoding == "jsonschema"
            assert json.loads(schema.data) == validator.schema
            validator.validate(body)
            assert (body["name"], body["message"], body["level"]) == (who, text, foxglove.INFO)
            assert body["timestamp"]["sec"] * 10**9 + body["timestamp"]["nsec"] == message.log_time
    users = [b for _, _, b in _messages(logs["sudoku"][0], foxglove.LOG_TOPIC) if b["name"] == "user"]
    assert users, "the sudoku transcript types lines: they are logged as the user's"


def _cells(body: dict, height: int) -> list[list[bytes]]:
    """The grid's cells as map rows (row 0 at the top), each cell's bytes."""
    data = base64.b64decode(body["data"], validate=True)
    stride, cell = body["row_stride"], body["cell_stride"]
    assert len(data) == stride * height and stride == body["column_count"] * cell
    rows = [data[i * stride:(i + 1) * stride] for i in range(height)][::-1]
    return [[row[c * cell:(c + 1) * cell] for c in range(body["column_count"])] for row in rows]


def test_world_grids_validate_and_show_the_map(logs) -> None:
    validator = _validator("foxglove.Grid")
    wall, person = foxglove.KINDS["wall"], foxglove.KINDS["person"]
    for scenario, (path, _, _) in logs.items():
        grids = _messages(path, foxglove.WORLD_TOPIC)
        assert grids, scenario
        for schema, message, body in grids:
            assert schema.name == "foxglove.Grid"
            validator.validate(body)
            assert body["timestamp"]["sec"] * 10**9 + body["timestamp"]["nsec"] == message.log_time
            names = [f["name"] for f in body["fields"]]
            assert names[:4] == ["red", "green", "blue", "alpha"] and names[4] == "kind"
        assert len({m.data for _, m, _ in grids}) == len(grids)  # written only when the world changed
    # evacuation: the walls of the file, its fires and exits, and the evacuee where the last step put it
    path = logs["evacuation"][0]
    contents = read_log(path)
    from coachbot.registry import SCENARIOS, load_domain

    building = load_domain(SCENARIOS["evacuation"], contents.attachments["domain.toml"].decode(), "b")
    _, _, body = _messages(path, foxglove.WORLD_TOPIC)[-1]
    cells = _cells(body, building.height)
    kinds = [[c[4] for c in row] for row in cells]
    assert [[k == wall for k in row] for row in kinds] == [[ch == "#" for ch in row] for row in building.terrain]
    last = [e for _, e in contents.events if e.kind == "world_step"][-1].data["position"]
    assert kinds[last[0]][last[1]] == person
    assert sum(row.count(person) for row in kinds) == 1
    for exit_ in building.exits:
        if tuple(exit_.cell) != tuple(last):
            assert kinds[exit_.cell[0]][exit_.cell[1]] == foxglove.KINDS["exit"]
    for fire in building.fires:
        assert kinds[fire[0]][fire[1]] == foxglove.KINDS["fire"]
    # sudoku: the 6x6 board, a block in each cell the last world step filled
    _, _, body = _messages(logs["sudoku"][0], foxglove.WORLD_TOPIC)[-1]
    sudoku = _cells(body, 6)
    assert body["column_count"] == 6
    filled = sum(c[4] in (foxglove.KINDS["fixed"], foxglove.KINDS["human"], foxglove.KINDS["robot"])
                 for row in sudoku for c in row)
    assert 0 < filled <= 36


@pytest.mark.parametrize("scenario", ["minesweeper", "treasure"])
def test_belief_heatmap_is_the_pmf(logs, scenario: str) -> None:
    path = logs[scenario][0]
    validator = _validator("foxglove.Grid")
    pmfs = {t: e.data["values"] for t, e in read_log(path).events if e.kind == "pmf"}
    grids = _messages(path, foxglove.BELIEF_TOPIC)
    assert grids
    matched = 0
    for _, message, body in grids:
        validator.validate(body)
        assert [f["name"] for f in body["fields"]] == ["red", "green", "blue", "alpha", "probability"]
        assert body["fields"][4]["type"] == foxglove.FLOAT32
        height = len(base64.b64decode(body["data"])) // body["row_stride"]
        walls = foxglove.PALETTE["wall"]
        probs = [struct.unpack("<f", c[4:8])[0] for row in _cells(body, height) for c in row
                 if tuple(c[:4]) != walls]
        assert all(0.0 <= p <= 1.0 for p in probs) and max(probs) > 0  # each square's chance of a target
        if message.log_time in pmfs:
            assert max(abs(a - b) for a, b in zip(probs, pmfs[message.log_time])) < 1e-3
            assert len(probs) == len(pmfs[message.log_time])
            matched += 1
    assert matched >= 1


# --------------------------------------------------------------------------- times and paths


def test_log_times_follow_the_session_clock(logs) -> None:
    for scenario, (path, clock, _) in logs.items():
        with open(path, "rb") as f:
            reader = make_reader(f)
            times = [(m.log_time, m.publish_time) for _, _, m in reader.iter_messages(log_time_order=False)]
            (attachment,) = list(reader.iter_attachments())
        assert all(log == pub for log, pub in times), scenario
        assert [t for t, _ in times] == sorted(t for t, _ in times)
        assert {t for t, _ in times} <= set(clock.readings[1:])
        assert attachment.log_time == clock.readings[0] == T0


def test_metadata_names_the_domain_relatively(logs, tmp_path, monkeypatch) -> None:
    for _scenario, (path, _, _) in logs.items():
        domain = read_log(path).metadata["coachbot"]["domain"]
        assert not os.path.isabs(domain) and str(REPO) not in domain
        assert (domains_dir() / domain).is_file(), domain
    assert portable_domain_path(str(domains_dir() / "evacuation" / "office.toml")) == "evacuation/office.toml"
    assert portable_domain_path("<generated>") == "<generated>"
    assert portable_domain_path("my/house.toml") == "my/house.toml"
    elsewhere = tmp_path / "far" / "house.toml"
    monkeypatch.chdir(tmp_path / ".." )
    assert portable_domain_path(str(elsewhere)) == f"{tmp_path.name}/far/house.toml"
    monkeypatch.chdir("/")
    assert portable_domain_path("/nowhere/near/house.toml") in ("nowhere/near/house.toml", "house.toml")


def test_log_times_never_go_back_when_the_clock_does(tmp_path) -> None:
    from coachbot.registry import open_scenario
    from coachbot.session.turns import UserTurn

    readings = iter([50, 100, 90, 80, 200])
    with SessionRunner(open_scenario("evacuation", seed=0), tmp_path / "t.mcap", clock=lambda: next(readings)) as run:
        run.start()
        for _ in range(3):
            run.step(UserTurn.tick())
    times = sorted({t for t, _ in read_log(tmp_path / "t.mcap").events})
    assert times == [100, 200]


# --------------------------------------------------------------------------- kill -9 and recover

CHILD = textwrap.dedent(
    """
    import sys
    from coachbot.registry import open_scenario
    from coachbot.session.runner import SessionRunner
    from coachbot.session.turns import UserTurn

    log, turns = sys.argv[1], int(sys.argv[2])
    runner = SessionRunner(open_scenario("evacuation", seed=3), log)
    runner.start()
    print("turn 0", flush=True)
    for turn in range(1, turns + 1):
        runner.step(UserTurn.say("why?") if turn % 4 == 0 else UserTurn.tick())
        print(f"turn {turn}", flush=True)
    print("ready", flush=True)
    sys.stdin.read()  # wait to be killed
    """
)


def _killed_log(path: Path, turns: int) -> None:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(path), str(turns)], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True)
    watchdog = threading.Timer(120, proc.kill)
    watchdog.start()
    try:
        lines = []
        while (line := proc.stdout.readline().strip()) != "ready":
            assert line, proc.stderr.read()
            lines.append(line)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        watchdog.cancel()
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for stream in (proc.stdin, proc.stdout, proc.stderr):
            stream.close()
    assert proc.returncode == -signal.SIGKILL and len(lines) == turns + 1


@pytest.fixture(scope="module")
def killed(tmp_path_factory) -> tuple[Path, int]:
    path = tmp_path_factory.mktemp("killed") / "killed.mcap"
    _killed_log(path, 9)
    return path, 9


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX SIGKILL")
def test_killed_log_keeps_every_completed_turn_and_recover_indexes_it(killed, tmp_path) -> None:
    from coachbot.registry import open_scenario
    from coachbot.session.turns import UserTurn

    path, turns = killed
    log = read_log(path)
    assert not log.complete and "without a footer" in log.error
    session = open_scenario("evacuation", seed=3)  # the same session in this process: the same events
    expected = list(session.start())
    for turn in range(1, turns + 1):
        expected += session.step(UserTurn.say("why?") if turn % 4 == 0 else UserTurn.tick())
    assert [e for _, e in log.events] == expected
    assert replay_log(path).identical
    with open(path, "rb") as f, pytest.raises(McapError):  # no footer and no summary: the seeking reader fails
        make_reader(f).get_summary()
    fixed = tmp_path / "fixed.mcap"
    report = recover_log(path, fixed)
    assert report.complete is False and report.events == len(expected) and report.dropped_messages == 0
    scanned = scan_counts(fixed)
    assert sum(scanned.values()) == report.messages
    indexed, summary = indexed_counts(fixed)
    assert indexed == scanned and message_index_counts(fixed, summary) == scanned
    again = read_log(fixed)
    assert again.complete and again.events == log.events
    assert again.metadata == log.metadata and again.attachments == log.attachments
    with open(fixed, "rb") as f:  # every message kept as it was: topic, sequence, times, bytes
        kept = [(c.topic, m.sequence, m.log_time, m.publish_time, m.data) for _, c, m in make_reader(f).iter_messages()]
    raw = read_log(path, records=True).records
    assert [(raw.channels[m.channel_id].topic, m.sequence, m.log_time, m.publish_time, bytes(m.data))
            for m in raw.messages] == [(t, s, lt, pt, bytes(d)) for t, s, lt, pt, d in kept]


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX SIGKILL")
def test_typescript_reader_reads_the_recovered_log(killed, node_reader, tmp_path) -> None:
    path, _ = killed
    fixed = tmp_path / "fixed.mcap"
    recover_log(path, fixed)
    before, after = ts_counts(node_reader, path, fixed)
    assert before["indexed_error"] is not None  # the killed file has no summary
    assert after["indexed_error"] is None and after["scan_error"] is None
    assert after["indexed"] == dict(scan_counts(fixed)) == {t: n for t, n in before["scan"].items()}


def test_recover_truncated_anywhere_keeps_a_prefix_of_whole_turns(logs, tmp_path) -> None:
    path, _, _ = logs["evacuation"]
    data = path.read_bytes()
    full = [e for _, e in read_log(path).events]
    cut, fixed = tmp_path / "cut.mcap", tmp_path / "fixed.mcap"
    previous = -1
    for size in range(200, len(data), max(1, len(data) // 40)):
        cut.write_bytes(data[:size])
        report = recover_log(cut, fixed, overwrite=True)
        events = read_log(fixed).events
        assert read_log(fixed).complete and [e for _, e in events] == full[: len(events)]
        if events and len(events) < len(full):  # a chunk is a turn: what is kept ends with a turn_plan
            assert events[-1][1].kind == "turn_plan"
        assert len(events) >= previous and report.events == len(events)
        previous = len(events)
        indexed, _ = indexed_counts(fixed) if events else (Counter(), None)
        assert sum(n for t, n in indexed.items() if t.startswith("/coachbot/")) == len(events)


# --------------------------------------------------------------------------- the recover command


def test_recover_command(killed, tmp_path, capsys) -> None:
    path, _ = killed
    out = tmp_path / "out.mcap"
    assert main(["recover", str(path), "-o", str(out)]) == 0
    said = capsys.readouterr().out
    assert f"{out}:" in said and "indexed" in said and "without a footer" in said
    size = out.stat().st_size
    assert main(["recover", str(path), "-o", str(out)]) == 2  # never replaced silently
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and str(out) in err and "--overwrite" in err and "Traceback" not in err
    assert out.stat().st_size == size
    assert main(["recover", str(path), "-o", str(out), "--overwrite", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["output"] == str(out) and report["complete"] is False and report["events"] > 0
    # the output may be the input itself, with --overwrite: written beside it and renamed
    copy = tmp_path / "copy.mcap"
    copy.write_bytes(path.read_bytes())
    assert main(["recover", str(copy), "-o", str(copy), "--overwrite"]) == 0
    capsys.readouterr()
    assert read_log(copy).complete and not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("content, expected", [(None, "no such file"), (b"", "empty"),
                                               (b"not an mcap file at all", "not an MCAP file")])
def test_recover_bad_input_is_one_line(tmp_path, capsys, content, expected) -> None:
    src = tmp_path / "in.mcap"
    if content is not None:
        src.write_bytes(content)
    code = main(["recover", str(src), "-o", str(tmp_path / "out.mcap")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and str(src) in err and expected in err and "Traceback" not in err
    assert not (tmp_path / "out.mcap").exists()
    assert main(["recover", str(src), "-o", str(tmp_path)]) == 2
    assert "folder" in capsys.readouterr().err


def test_recover_command_subprocess_exit_code(killed, tmp_path) -> None:
    """The real command line: exit 2 and one line on stderr, no traceback."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    done = subprocess.run([sys.executable, "-m", "coachbot", "recover", str(tmp_path / "missing.mcap"), "-o",
                           str(tmp_path / "x.mcap")], capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "missing.mcap: no such file" in done.stderr


def test_bench_log_quick_json(capsys) -> None:
    assert main(["bench", "log", "--quick", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    rows = {r["writer"]: r for r in out["rows"]}
    base = rows["old: unchunked, events only (baseline)"]
    assert base["ratio"] == 1.0 and base["indexed"] is False
    default = rows["chunk per turn, zstd, + foxglove (default)"]
    assert default["indexed"] is True and default["us_per_turn"] > 0 and default["kB_per_session"] > 0
    assert len(rows) == 6 and out["settings"]["turns"] > 0
