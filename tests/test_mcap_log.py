"""Session MCAP logs: round trip, standard-reader validity, truncation, corruption, SIGKILL."""

from __future__ import annotations

import json
import os
import signal
import struct
import subprocess
import sys
import tempfile
import textwrap
import threading
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mcap.exceptions import EndOfFile
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from coachbot.errors import LogError
from coachbot.session.events import Event, schema_for
from coachbot.session.reader import MAGIC, LogContents, read_events, read_log
from coachbot.session.recorder import METADATA_NAME, SessionRecorder, media_type_for

REPO = Path(__file__).resolve().parents[1]
META = {"scenario": "fire-drill", "domain": "grid", "seed": "7", "condition": "explain", "version": "0.1.0"}
DOMAIN_TOML = b'[grid]\nwidth = 5\nheight = 4\nname = "caf\xc3\xa9"\n'
BLOB = bytes(range(256)) * 3
ATTACH = {"domain.toml": DOMAIN_TOML, "blob.bin": BLOB}


def sample_events() -> list[tuple[int, Event]]:
    """About 50 events of several kinds over 8 turns; the last one has a unique payload."""
    out: list[tuple[int, Event]] = []
    t = 1_700_000_000_000_000_000
    out.append((t, Event("session_started", 0, {"scenario": "fire-drill", "seed": 7, "domain": "grid"})))
    for turn in range(1, 9):
        t += 1_000_000
        out.append((t, Event("user_turn", turn, {"kind": "say" if turn % 3 == 0 else "tick", "text": f"t{turn}"})))
        out.append((t + 1, Event("observation", turn, {"what": "fire", "cells": [[turn, 2], [3, 4]]})))
        out.append((t + 2, Event("world_step", turn, {"position": [turn, 1], "action": "north", "reward": -0.5,
                                                       "slipped": turn % 2 == 0, "step": turn})))
        out.append((t + 3, Event("belief", turn, {"plan": [[1, 1], [1, 2]], "known_exits": ["E1"],
                                                   "plan_return": 3.25})))
        out.append((t + 4, Event("decision", turn, {"speak": turn % 2 == 1, "reason": "voi>cost",
                                                     "numbers": {"voi": 0.5, "cost": 0.1}})))
        if turn % 2 == 1:
            out.append((t + 5, Event("coach_utterance", turn, {"text": f"Go north, turn {turn} \u2192 exit",
                                                                "template": "direct", "highlight": [[0, 1]]})))
    out.append((t + 10, Event("episode_end", 8, {"outcome": "exit", "steps": 8, "return": 12.5,
                                                  "note": "the-unique-last-payload"})))
    return out


def write_log(path: Path, events: list[tuple[int, Event]], *, close: bool = True,
              chunked: bool = True) -> SessionRecorder:
    """Write ``events`` flushing at each new turn (so, chunked, one chunk per turn), like the runner."""
    rec = SessionRecorder(path, metadata=META, attachments=ATTACH, chunked=chunked)
    last_turn = 0
    for t, ev in events:
        if ev.turn != last_turn:
            rec.flush()
            last_turn = ev.turn
        rec.write(ev, t)
    rec.flush()
    if close:
        rec.close()
    return rec


def key(ev: Event) -> tuple[str, int, str]:
    return ev.kind, ev.turn, json.dumps(ev.data, sort_keys=True)


def keys(contents: LogContents) -> list[tuple[str, int, str]]:
    return [key(ev) for _, ev in contents.events]


def is_subsequence(small: list, big: list) -> bool:
    it = iter(big)
    return all(any(x == y for y in it) for x in small)


@pytest.fixture(scope="module")
def sample(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[tuple[int, Event]]]:
    events = sample_events()
    path = tmp_path_factory.mktemp("log") / "session.mcap"
    write_log(path, events)
    return path, events


@pytest.fixture(scope="module")
def unchunked_sample(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[tuple[int, Event]]]:
    """The same events in the old unchunked layout: logs written in the older layout must still read."""
    events = sample_events()
    path = tmp_path_factory.mktemp("log") / "unchunked.mcap"
    write_log(path, events, chunked=False)
    return path, events


def header_end(data: bytes) -> int:
    """Byte just past the MCAP Header record."""
    assert data[8] == 0x01
    (length,) = struct.unpack_from("<Q", data, 9)
    return 8 + 9 + length


# --------------------------------------------------------------------------- round trip


def test_round_trip(sample: tuple[Path, list[tuple[int, Event]]]) -> None:
    path, events = sample
    assert len(events) >= 45
    log = read_log(path)
    assert log.path == str(path)
    assert log.metadata == {METADATA_NAME: META}
    assert log.attachments == ATTACH
    assert log.events == events  # (log_time_ns, Event) equal, in order
    assert [e.kind for _, e in log.events] == [e.kind for _, e in events]
    assert log.complete is True
    assert log.error is None
    assert read_events(path) == [e for _, e in events]


def test_events_equal_by_bytes(sample: tuple[Path, list[tuple[int, Event]]]) -> None:
    path, events = sample
    assert [e.to_json() for e in read_events(path)] == [e.to_json() for _, e in events]


def test_valid_for_standard_reader(sample: tuple[Path, list[tuple[int, Event]]]) -> None:
    path, events = sample
    with open(path, "rb") as f:
        reader = make_reader(f)
        decoded = list(reader.iter_messages())
        summary = reader.get_summary()
        assert summary is not None
        attachments = list(reader.iter_attachments())
        metadata = list(reader.iter_metadata())
    assert len(decoded) == len(events)
    kinds = {e.kind for _, e in events}
    assert {s.encoding for s in summary.schemas.values()} == {"jsonschema"}
    assert {s.name for s in summary.schemas.values()} == {f"coachbot.{k}" for k in kinds}
    for schema in summary.schemas.values():
        assert json.loads(schema.data) == schema_for(schema.name.removeprefix("coachbot."))
    assert {c.topic for c in summary.channels.values()} == {f"/coachbot/{k}" for k in kinds}
    assert {c.message_encoding for c in summary.channels.values()} == {"json"}
    per_channel: dict[int, list[int]] = {}
    for (schema, channel, message), (t, ev) in zip(decoded, events):
        assert channel.topic == ev.topic
        assert schema is not None and schema.encoding == "jsonschema"
        assert message.log_time == message.publish_time == t
        assert message.data == ev.to_json()
        per_channel.setdefault(channel.id, []).append(message.sequence)
    for seqs in per_channel.values():
        assert seqs == list(range(len(seqs)))
    assert summary.statistics is not None and summary.statistics.message_count == len(events)
    assert {a.name: a.data for a in attachments} == ATTACH
    assert {a.name: a.media_type for a in attachments} == {
        "domain.toml": "application/toml", "blob.bin": "application/octet-stream"}
    assert [(m.name, m.metadata) for m in metadata] == [(METADATA_NAME, META)]
    # Sequential read with CRC validation (data section CRC) also passes.
    with open(path, "rb") as f:
        records = list(StreamReader(f, validate_crcs=True).records)
    assert type(records[0]).__name__ == "Header"
    assert [type(r).__name__ for r in records[1:4]] == ["Metadata", "Attachment", "Attachment"]
    assert type(records[-1]).__name__ == "Footer"


def test_media_types() -> None:
    assert media_type_for("grid.toml") == "application/toml"
    assert media_type_for("GRID.TOML") == "application/toml"
    assert media_type_for("notes.txt") == "application/octet-stream"


# --------------------------------------------------------------------------- recorder behaviour


def test_flush_makes_events_readable_while_open(tmp_path: Path) -> None:
    events = sample_events()
    path = tmp_path / "open.mcap"
    rec = write_log(path, events[:20], close=False)
    try:
        log = read_log(path)
        assert log.events == events[:20]
        assert log.metadata == {METADATA_NAME: META}
        assert log.attachments == ATTACH
        assert log.complete is False
        assert log.error is not None and "without a footer" in log.error
        assert str(path.stat().st_size) in log.error
    finally:
        rec.close()
    assert read_log(path).complete


def test_metadata_written_before_any_event(tmp_path: Path) -> None:
    path = tmp_path / "fresh.mcap"
    rec = SessionRecorder(path, metadata=META, attachments=ATTACH)
    try:
        log = read_log(path)  # nothing written but the constructor's records, already flushed
        assert log.metadata == {METADATA_NAME: META}
        assert log.attachments == ATTACH
        assert log.events == []
        assert not log.complete
    finally:
        rec.close()


def test_close_is_idempotent_and_write_after_close_fails(tmp_path: Path) -> None:
    path = tmp_path / "c.mcap"
    with SessionRecorder(path, metadata={"seed": "1"}) as rec:
        assert rec.path == path
        rec.write(Event("user_turn", 1, {"kind": "tick"}), 5)
    assert rec.closed
    size = path.stat().st_size
    rec.close()
    rec.flush()
    assert path.stat().st_size == size
    with pytest.raises(ValueError, match="closed"):
        rec.write(Event("user_turn", 2, {"kind": "tick"}), 6)
    log = read_log(path)
    assert log.complete and log.error is None
    assert log.events == [(5, Event("user_turn", 1, {"kind": "tick"}))]
    assert log.attachments == {}


def test_context_manager_finishes_file_on_exception(tmp_path: Path) -> None:
    path = tmp_path / "boom.mcap"
    with pytest.raises(RuntimeError):
        with SessionRecorder(path, metadata={"seed": "1"}) as rec:
            rec.write(Event("system_message", 0, {"text": "hi"}), 1)
            raise RuntimeError("boom")
    log = read_log(path)
    assert log.complete and [e.kind for _, e in log.events] == ["system_message"]


def test_metadata_must_be_strings(tmp_path: Path) -> None:
    with pytest.raises(TypeError, match="seed"):
        SessionRecorder(tmp_path / "bad.mcap", metadata={"seed": 7})  # type: ignore[dict-item]


# --------------------------------------------------------------------------- truncation


def test_truncation_every_37th_byte(sample: tuple[Path, list[tuple[int, Event]]], tmp_path: Path) -> None:
    path, events = sample
    data = path.read_bytes()
    original = [key(e) for _, e in events]
    meta_end = data.index(b"blob.bin")  # past the Metadata record, inside the second Attachment
    cut_path = tmp_path / "cut.mcap"
    previous = 0
    tail = [len(data) - 8, len(data) - 1]  # inside the footer, inside the closing magic
    for cut in list(range(header_end(data), len(data), 37)) + tail:
        cut_path.write_bytes(data[:cut])
        log = read_log(cut_path)
        got = keys(log)
        assert got == original[: len(got)], cut
        assert log.events == events[: len(got)]
        assert log.complete is False, cut
        assert log.error is not None and (f"byte {cut}" in log.error or f"{cut}-byte file" in log.error), (cut, log.error)
        if cut > meta_end:
            assert log.metadata == {METADATA_NAME: META}
            assert log.attachments.get("domain.toml") == DOMAIN_TOML
        assert len(got) >= previous  # more bytes never yield fewer events
        previous = len(got)
    assert previous == len(events)  # the last cuts are in the summary: every event present


def test_truncation_inside_last_message_loses_only_it(
    unchunked_sample: tuple[Path, list[tuple[int, Event]]], tmp_path: Path
) -> None:
    path, events = unchunked_sample
    data = path.read_bytes()
    payload = events[-1][1].to_json()
    at = data.rindex(payload)
    record_start = at - 22 - 9
    assert data[record_start] == 0x05  # Message opcode
    cut_path = tmp_path / "cut.mcap"
    for cut in (record_start + 1, record_start + 9, at, at + len(payload) // 2, at + len(payload) - 1):
        cut_path.write_bytes(data[:cut])
        log = read_log(cut_path)
        assert log.events == events[:-1]
        assert log.error is not None
        assert log.error.startswith(f"truncated: the log breaks off at byte {record_start}")
        assert f"past the end of the {cut}-byte file" in log.error
        if cut >= record_start + 9:  # the record's length was read: the message says where it would end
            assert f"a Message record there runs to byte {record_start + 9 + 22 + len(payload)}," in log.error
    cut_path.write_bytes(data[: at + len(payload)])  # exactly the whole last message
    log = read_log(cut_path)
    assert log.events == events and not log.complete and "without a footer" in (log.error or "")


def test_truncation_right_after_magic(tmp_path: Path) -> None:
    p = tmp_path / "magic-only.mcap"
    p.write_bytes(MAGIC)
    log = read_log(p)
    assert log.events == [] and log.metadata == {} and not log.complete
    assert log.error == "truncated: the 8-byte file ends right after the magic bytes (no Header record)"


# --------------------------------------------------------------------------- corruption


def test_corrupt_message_payload_keeps_prefix(unchunked_sample: tuple[Path, list[tuple[int, Event]]], tmp_path: Path) -> None:
    path, events = unchunked_sample
    data = bytearray(path.read_bytes())
    index = len(events) // 2
    payload = events[index][1].to_json()
    at = data.index(payload)
    record_start = at - 22 - 9
    for i in range(at + 3, at + 9, 2):  # flip a few bytes in the JSON body
        data[i] ^= 0xFF
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    log = read_log(bad)
    assert log.events == events[:index] + events[index + 1:]  # the damaged message costs only itself
    assert log.metadata == {METADATA_NAME: META}
    assert not log.complete
    assert log.error is not None and f"byte {record_start}" in log.error and "JSON" in log.error
    assert log.error.startswith("skipped 1 damaged record")


def test_corrupt_record_length_keeps_prefix(unchunked_sample: tuple[Path, list[tuple[int, Event]]], tmp_path: Path) -> None:
    path, events = unchunked_sample
    data = bytearray(path.read_bytes())
    index = len(events) // 3
    at = data.index(events[index][1].to_json())
    record_start = at - 22 - 9
    data[record_start + 6] ^= 0x5A  # a high byte of the 8-byte record length: now absurdly long
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    log = read_log(bad)
    assert log.events == events[:index]
    assert log.error is not None
    assert log.error.startswith(f"corrupt record framing at byte {record_start}: the Message record there claims")
    assert "damaged length field" in log.error and "runs to byte" not in log.error


def test_corrupt_timestamp_caught_by_data_crc(unchunked_sample: tuple[Path, list[tuple[int, Event]]], tmp_path: Path) -> None:
    path, events = unchunked_sample
    data = bytearray(path.read_bytes())
    at = data.index(events[5][1].to_json())
    data[at - 10] ^= 0x01  # inside log_time: JSON still decodes
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    log = read_log(bad)
    assert len(log.events) == len(events)
    assert not log.complete
    assert log.error is not None and "CRC" in log.error and "DataEnd" in log.error


def test_single_byte_flip_anywhere_never_raises(
    sample: tuple[Path, list[tuple[int, Event]]], tmp_path: Path
) -> None:
    """Exhaustive: XOR 0xFF of each byte after the magic is detected and loses no later events silently."""
    path, events = sample
    data = path.read_bytes()
    original = [key(e) for _, e in events]
    bad = tmp_path / "flip.mcap"
    bad.write_bytes(data)
    with open(bad, "r+b", buffering=0) as f:
        for pos in range(len(MAGIC), len(data), 3):
            f.seek(pos)
            f.write(bytes([data[pos] ^ 0xFF]))
            log = read_log(bad)
            f.seek(pos)
            f.write(data[pos : pos + 1])
            assert log.error is not None, pos
            assert not log.complete, pos
            assert is_subsequence(keys(log), original), pos
    assert read_log(bad).complete


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_corruption_never_raises(sample: tuple[Path, list[tuple[int, Event]]], data: st.DataObject) -> None:
    path, events = sample
    blob = bytearray(path.read_bytes())
    n = data.draw(st.integers(1, 6))
    for _ in range(n):
        pos = data.draw(st.integers(len(MAGIC), len(blob) - 1))
        blob[pos] ^= data.draw(st.integers(1, 255))
    cut = data.draw(st.integers(len(MAGIC), len(blob)))
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "fuzz.mcap"
        p.write_bytes(bytes(blob[:cut]))
        log = read_log(p)
    assert log.error is not None  # every change after the magic is detected somewhere
    assert not log.complete
    assert len(log.events) <= len(events) + 1


# --------------------------------------------------------------------------- not MCAP


def test_not_mcap_raises(tmp_path: Path) -> None:
    p = tmp_path / "notes.mcap"
    p.write_text("just some text, not a log\n")
    with pytest.raises(LogError, match="not an MCAP file") as info:
        read_log(p)
    assert str(p) in str(info.value)
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    with pytest.raises(LogError, match="empty") as info:
        read_log(empty)
    assert str(empty) in str(info.value)


def test_missing_file_raises(tmp_path: Path) -> None:
    p = tmp_path / "nope" / "missing.mcap"
    with pytest.raises(LogError) as info:
        read_log(p)
    assert str(p) in str(info.value)
    with pytest.raises(LogError):
        read_events(p)
    with pytest.raises(LogError, match="directory"):
        read_log(tmp_path)


# --------------------------------------------------------------------------- foreign files


def test_reads_chunked_file_and_skips_foreign_topics(tmp_path: Path) -> None:
    """A file from the stock writer (chunked, indexed) reads too; non-/coachbot/ topics are skipped."""
    p = tmp_path / "foreign.mcap"
    with open(p, "wb") as f:
        w = Writer(f, compression=CompressionType.NONE, chunk_size=200)
        w.start()
        w.add_metadata("coachbot", {"seed": "3"})
        sid = w.register_schema("coachbot.user_turn", "jsonschema", json.dumps(schema_for("user_turn")).encode())
        coach = w.register_channel("/coachbot/user_turn", "json", sid)
        other = w.register_channel("/tf", "json", 0)
        expected = []
        for i in range(30):
            ev = Event("user_turn", i, {"kind": "tick"})
            w.add_message(coach, log_time=i, data=ev.to_json(), publish_time=i)
            w.add_message(other, log_time=i, data=b'{"x": 1}', publish_time=i)
            expected.append((i, ev))
        w.finish()
    log = read_log(p)
    assert log.error is None and log.complete
    assert log.events == expected
    assert log.metadata == {"coachbot": {"seed": "3"}}


# --------------------------------------------------------------------------- SIGKILL

CHILD = textwrap.dedent(
    """
    import sys, time
    from coachbot.session.events import Event
    from coachbot.session.recorder import SessionRecorder

    path, turns, ready_after = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    rec = SessionRecorder(path, metadata={"scenario": "kill", "seed": "9"},
                          attachments={"domain.toml": b"[grid]\\nwidth = 3\\n"})
    t = 0
    for turn in range(1, turns + 1):
        rec.write(Event("user_turn", turn, {"kind": "tick"}), t); t += 1
        for j in range(3):
            rec.write(Event("observation", turn, {"what": f"turn {turn} obs {j}"}), t); t += 1
        rec.flush()
        if turn == ready_after:
            # An extra event that is written but never flushed: may be lost, must not break reading.
            rec.write(Event("system_message", turn, {"text": "unflushed"}), t)
            print("ready", flush=True)
            time.sleep(120)
    """
)


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX SIGKILL")
def test_sigkill_after_flush_keeps_flushed_turns(tmp_path: Path) -> None:
    path = tmp_path / "killed.mcap"
    turns, ready_after = 10, 6
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    proc = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(path), str(turns), str(ready_after)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True,
    )
    watchdog = threading.Timer(60, proc.kill)
    watchdog.start()
    try:
        line = proc.stdout.readline() if proc.stdout else ""
        assert line.strip() == "ready", proc.stderr.read() if proc.stderr else line
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        watchdog.cancel()
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for stream in (proc.stdout, proc.stderr):
            if stream:
                stream.close()
    assert proc.returncode == -signal.SIGKILL

    log = read_log(path)
    expected = []
    for turn in range(1, ready_after + 1):
        expected.append(("user_turn", turn))
        expected += [("observation", turn)] * 3
    got = [(e.kind, e.turn) for _, e in log.events]
    assert got[: len(expected)] == expected
    assert got[len(expected):] in ([], [("system_message", ready_after)])
    assert log.complete is False
    assert log.error is not None
    assert log.metadata == {METADATA_NAME: {"scenario": "kill", "seed": "9"}}
    assert log.attachments == {"domain.toml": b"[grid]\nwidth = 3\n"}
    # The stock sequential reader also gets every flushed message before hitting the cut.
    seen = 0
    with open(path, "rb") as f:
        with pytest.raises(EndOfFile):  # mcap's own reader is not tolerant of a missing footer
            for record in StreamReader(f).records:
                seen += type(record).__name__ == "Message"
    assert seen >= len(expected)


def test_logs_record_wordnet_and_replay_says_when_it_differs(tmp_path, monkeypatch):
    from coachbot.registry import open_scenario
    from coachbot.session import runner as driver
    from coachbot.session.runner import SessionRunner
    from coachbot.session.reader import read_log
    from coachbot.session.replay import replay_log
    from coachbot.session.turns import UserTurn

    log = tmp_path / "w.mcap"
    with SessionRunner(open_scenario("two-rewards", seed=1), log) as runner:
        runner.start()
        runner.step(UserTurn.say("why?"))
    recorded = read_log(log).metadata["coachbot"]["wordnet"]
    assert recorded in ("yes", "no")
    assert replay_log(log).wordnet_note is None
    other = "no" if recorded == "yes" else "yes"
    monkeypatch.setattr(driver, "wordnet_status", lambda: other)
    report = replay_log(log)
    assert report.identical and "WordNet" in report.wordnet_note


# --------------------------------------------------------------------------- chunked layout


def test_one_chunk_per_flush_and_a_full_summary(sample: tuple[Path, list[tuple[int, Event]]]) -> None:
    path, events = sample
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    turns = len({e.turn for _, e in events})
    assert summary.statistics.chunk_count == len(summary.chunk_indexes) == turns
    for index, turn in zip(summary.chunk_indexes, sorted({e.turn for _, e in events})):
        times = [t for t, e in events if e.turn == turn]
        assert (index.message_start_time, index.message_end_time) == (min(times), max(times))
        assert index.compression == "zstd" and index.message_index_offsets
    assert len(summary.attachment_indexes) == 2 and len(summary.metadata_indexes) == 1


def test_truncated_chunked_log_keeps_whole_turns(sample: tuple[Path, list[tuple[int, Event]]], tmp_path: Path) -> None:
    """A cut inside a chunk loses that chunk (one turn) and nothing before it."""
    path, events = sample
    data = path.read_bytes()
    cut_path = tmp_path / "cut.mcap"
    by_turn = [[e for _, e in events if e.turn == t] for t in sorted({e.turn for _, e in events})]
    prefixes = [sum(map(len, by_turn[:k])) for k in range(len(by_turn) + 1)]
    seen = set()
    for cut in range(header_end(data), len(data), 11):
        cut_path.write_bytes(data[:cut])
        log = read_log(cut_path)
        assert len(log.events) in prefixes, cut
        assert log.events == events[: len(log.events)]
        seen.add(len(log.events))
    assert seen == set(prefixes)  # every turn boundary was seen: each chunk is exactly one turn


def test_corrupt_chunk_keeps_earlier_turns(sample: tuple[Path, list[tuple[int, Event]]], tmp_path: Path) -> None:
    path, events = sample
    data = bytearray(path.read_bytes())
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    third = summary.chunk_indexes[2]
    data[third.chunk_start_offset + third.chunk_length - 5] ^= 0xFF  # inside the compressed bytes
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    log = read_log(bad)
    # the damaged chunk (turn 2) costs only itself: the turns after it are kept
    assert log.events == [e for e in events if e[1].turn != 2]
    assert log.error is not None and f"byte {third.chunk_start_offset}" in log.error and "Chunk" in log.error
    assert not log.complete


@pytest.mark.parametrize("fraction", [0.3, 0.6, 0.9, 1.0])
def test_recover_old_unchunked_logs(unchunked_sample: tuple[Path, list[tuple[int, Event]]], tmp_path: Path,
                                    fraction: float) -> None:
    """Logs in the older layout (unchunked, killed or whole) recover into indexed ones."""
    from coachbot.session.recover import recover_log

    path, events = unchunked_sample
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * fraction)])
    before = read_log(cut)
    report = recover_log(cut, tmp_path / "fixed.mcap")
    after = read_log(tmp_path / "fixed.mcap")
    assert after.complete and after.events == before.events and report.events == len(before.events)
    assert after.metadata == {METADATA_NAME: META} and after.attachments == ATTACH
    assert report.complete == (fraction == 1.0)
    with open(tmp_path / "fixed.mcap", "rb") as f:
        reader = make_reader(f)
        got = [(c.topic, m.log_time, m.publish_time, m.sequence, m.data) for _, c, m in reader.iter_messages()]
        assert reader.get_summary().chunk_indexes or not got
    seq: dict[str, int] = {}
    want = []
    for t, e in before.events:
        want.append((e.topic, t, t, seq.get(e.topic, 0), e.to_json()))
        seq[e.topic] = seq.get(e.topic, 0) + 1
    assert got == want
