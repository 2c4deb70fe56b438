"""Read a session MCAP log, tolerating truncation and corruption.

Records are read one after another from the start of the file, never through the summary or
indexes: a recorder killed mid-session leaves neither. Framing (opcode + length) is checked here so
that an error can name the byte offset and the record kind; record bodies are decoded with
:mod:`mcap.records`, the same parsers :class:`mcap.stream_reader.StreamReader` uses. At the
first truncated record, or one whose framing is broken, reading stops and everything before it is
kept. A damaged record whose framing is intact (bad JSON in a message, a chunk or attachment whose
CRC fails, an unparsable metadata record) costs only itself: it is skipped, listed in
:attr:`LogContents.damaged`, and reading goes on with the next record.

Only a missing file or a file that is not MCAP at all (empty, bad magic bytes) raises
:class:`~coachbot.errors.LogError`; every later problem is reported in :attr:`LogContents.error`.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path

from mcap.data_stream import ReadDataStream
from mcap.exceptions import EndOfFile
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    Channel,
    Chunk,
    DataEnd,
    Footer,
    Header,
    Message,
    Metadata,
    Schema,
)
from mcap.stream_reader import get_chunk_data_stream

from coachbot.errors import LogError
from coachbot.session.events import TOPIC_PREFIX, Event

MAGIC = b"\x89MCAP0\r\n"
_RECORD_PREFIX = 9  # opcode (1 byte) + record length (8 bytes)
_MESSAGE_FIXED = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_FOOTER_FIXED = 8 + 8  # summary start, summary offset start (the CRC covers these)


@dataclass
class LogContents:
    """Everything recovered from one session log.

    Attributes:
        path: The file read.
        metadata: Metadata records by name (the recorder writes one named ``"coachbot"``).
        attachments: Attachment bytes by name.
        events: ``(log_time_ns, event)`` for every ``/coachbot/`` message, in file order.
        complete: True iff the file ended with a valid footer and closing magic bytes.
        error: Where reading stopped and why, or None if the file was read to a clean end.
    """

    path: str
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: dict[str, bytes] = field(default_factory=dict)
    events: list[tuple[int, Event]] = field(default_factory=list)
    complete: bool = False
    error: str | None = None
    #: With ``read_log(..., records=True)``: every record needed to write the file again.
    records: "LogRecords | None" = None
    #: Damaged records skipped (framing intact, body bad), one reason each, in file order.
    damaged: list[str] = field(default_factory=list)
    #: Attachments present but damaged (CRC mismatch, unparsable): name -> reason.
    damaged_attachments: dict[str, str] = field(default_factory=dict)


@dataclass
class LogRecords:
    """The records of a log as read (for ``coachbot recover``): every topic, not only ``/coachbot/``.

    Attributes:
        schemas: Schema records by id.
        channels: Channel records by id.
        messages: Every Message record on every channel, in file order.
        metadata: Metadata records in file order.
        attachments: Attachment records in file order.
    """

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    metadata: list[Metadata] = field(default_factory=list)
    attachments: list[Attachment] = field(default_factory=list)


class _Broken(Exception):
    """Internal: reading must stop; the message is the user-facing reason."""


class _Damaged(Exception):
    """Internal: this record is damaged but its framing is intact; skip it and go on."""


#: A chunk claiming to decompress to more than this is damaged (the recorder closes chunks at 4 MiB).
_MAX_CHUNK = 256 * 1024 * 1024
#: A record longer than this that runs past the end of the file has a damaged length field (a
#: flipped high byte); a shorter one means the file is truncated.
_MAX_RECORD = _MAX_CHUNK
#: Damaged records named one by one in :attr:`LogContents.error`; the rest are counted.
_NAMED_DAMAGE = 3


class _ExactStream(ReadDataStream):
    """A :class:`ReadDataStream` that fails on a short read instead of returning fewer bytes."""

    def read(self, length: int) -> bytes:
        data = super().read(length)
        if len(data) != length:
            raise EndOfFile()
        return data


def _record_name(opcode: int) -> str:
    try:
        return Opcode(opcode).name.title().replace("_", "")  # e.g. "Message", "DataEnd"
    except ValueError:
        return f"unknown (opcode 0x{opcode:02x})"


def _attachment_name(body: memoryview) -> str | None:
    """The name of a damaged attachment, if its first fields still read (log time, create time, name)."""
    try:
        (n,) = struct.unpack_from("<I", body, 16)
        if n > len(body) - 20:
            return None
        return bytes(body[20:20 + n]).decode("utf-8")
    except (struct.error, UnicodeDecodeError):
        return None


def _load(path: Path) -> bytes:
    import stat

    try:
        if not stat.S_ISREG(path.stat().st_mode) and not path.is_dir():  # a FIFO or device: never block on it
            raise LogError(f"{path}: not a regular file (a FIFO, socket or device); expected an MCAP file")
    except OSError:
        pass  # read_bytes below words the real problem
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise LogError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise LogError(f"{path}: is a directory, not an MCAP file") from None
    except OSError as exc:
        raise LogError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if not data:
        raise LogError(f"{path}: not an MCAP file (empty file)")
    if data[: len(MAGIC)] != MAGIC:
        raise LogError(f"{path}: not an MCAP file (bad magic bytes)")
    return data


def _read_message(body: memoryview) -> Message:
    """A Message record from its body: the fixed fields, then the payload.

    Raises:
        ValueError: The body is shorter than the fixed fields.
    """
    if len(body) < _MESSAGE_FIXED.size:
        raise ValueError(f"{len(body)} bytes is too short")
    channel_id, seq, log_time, pub = _MESSAGE_FIXED.unpack_from(body)
    return Message(channel_id=channel_id, sequence=seq, log_time=log_time, publish_time=pub,
                   data=bytes(body[_MESSAGE_FIXED.size:]))


def _chunk_records(chunk: Chunk, pos: int, damaged: list[str]) -> list:
    """The records in a chunk; a damaged inner record is skipped (its reason appended to ``damaged``),
    a chunk that will not decompress is lost (:class:`_Damaged`).

    A CRC mismatch over the decompressed bytes loses the chunk (one turn): a changed message may
    still be valid JSON, and which one changed is unknown.
    """
    if chunk.uncompressed_size > _MAX_CHUNK:
        raise _Damaged(f"corrupt Chunk record at byte {pos}: claims {chunk.uncompressed_size} uncompressed "
                       f"bytes (at most {_MAX_CHUNK}); its messages are lost")
    try:
        data_stream, length = get_chunk_data_stream(chunk, validate_crc=False)
        data = data_stream.read(length)
    except Exception as exc:
        raise _Damaged(f"corrupt Chunk record at byte {pos}: cannot decompress ({type(exc).__name__}: {exc}); "
                       "its messages are lost") from None
    if chunk.uncompressed_crc != 0 and zlib.crc32(data) != chunk.uncompressed_crc:
        # which message changed is unknown, and a changed one may still be valid JSON: lose the chunk
        raise _Damaged(f"corrupt Chunk record at byte {pos}: CRC mismatch (stored {chunk.uncompressed_crc:#010x}, "
                       f"computed {zlib.crc32(data):#010x}); its messages are lost")
    out, at, view = [], 0, memoryview(data)
    while at < len(data):
        if len(data) - at < _RECORD_PREFIX:
            raise _Damaged(f"corrupt Chunk record at byte {pos}: a record header breaks off inside it")
        opcode = data[at]
        (size,) = struct.unpack_from("<Q", data, at + 1)
        end = at + _RECORD_PREFIX + size
        if end > len(data):
            damaged.append(f"corrupt Chunk record at byte {pos}: an inner {_record_name(opcode)} "
                           f"record claims {size} bytes, past the chunk's end; the rest of it is lost")
            break
        body = view[at + _RECORD_PREFIX:end]
        try:
            if opcode == Opcode.MESSAGE:
                out.append(_read_message(body))
            elif opcode == Opcode.CHANNEL:
                out.append(Channel.read(_ExactStream(BytesIO(body))))
            elif opcode == Opcode.SCHEMA:
                out.append(Schema.read(_ExactStream(BytesIO(body))))
        except Exception as exc:
            damaged.append(f"corrupt {_record_name(opcode)} record in the Chunk at byte {pos}: "
                           f"{type(exc).__name__}: {exc}")
        at = end
    return out


class _Parser:
    """Sequential record walker over an in-memory MCAP file."""

    def __init__(self, path: str, data: bytes, records: bool = False) -> None:
        self.out = LogContents(path=path)
        self.records = LogRecords() if records else None
        self.out.records = self.records
        self.data = data
        self.view = memoryview(data)
        self.channels: dict[int, Channel] = {}
        self.data_end: int | None = None  # byte just past the DataEnd record, once seen

    def run(self) -> LogContents:
        size = len(self.data)
        pos = len(MAGIC)
        try:
            if pos == size:
                raise _Broken(f"truncated: the {size}-byte file ends right after the magic bytes (no Header record)")
            while pos < size:
                if size - pos < _RECORD_PREFIX:
                    raise _Broken(
                        f"truncated: the log breaks off at byte {pos}, where a record starts "
                        f"(its {_RECORD_PREFIX}-byte header runs past the end of the {size}-byte file)"
                    )
                opcode = self.data[pos]
                (length,) = struct.unpack_from("<Q", self.data, pos + 1)
                end = pos + _RECORD_PREFIX + length
                if end > size:
                    if length > _MAX_RECORD:  # no coachbot record is this long: the length field is damaged
                        raise _Broken(
                            f"corrupt record framing at byte {pos}: the {_record_name(opcode)} record there "
                            f"claims a length of {length} bytes (more than the whole {size}-byte file, and than any record "
                            f"coachbot writes) "
                            f"(a damaged length field); kept what came before byte {pos}"
                        )
                    raise _Broken(
                        f"truncated: the log breaks off at byte {pos} (a {_record_name(opcode)} record there "
                        f"runs to byte {end}, past the end of the {size}-byte file)"
                    )
                if pos == len(MAGIC) and opcode != Opcode.HEADER:
                    raise _Broken(
                        f"corrupt file: expected a Header record at byte {pos}, found {_record_name(opcode)}"
                    )
                body = self.view[pos + _RECORD_PREFIX : end]
                try:
                    footer = self._record(opcode, pos, body)
                except _Broken:
                    raise
                except _Damaged as damaged:  # framing intact: only this record is lost
                    self.out.damaged.append(str(damaged))
                    footer = None
                except Exception as exc:  # a body that does not parse: skip the record if it is data
                    reason = f"corrupt {_record_name(opcode)} record at byte {pos}: {type(exc).__name__}: {exc}"
                    if opcode in (Opcode.HEADER, Opcode.DATA_END, Opcode.FOOTER):
                        raise _Broken(reason) from None
                    self.out.damaged.append(reason)
                    footer = None
                if opcode == Opcode.DATA_END:
                    self.data_end = end
                if footer is not None:
                    self._footer(footer, pos, end)
                    return self.out
                pos = end
            raise _Broken(f"ends at byte {size} without a footer (the recorder was not closed)")
        except _Broken as broken:
            self.out.error = str(broken)
        finally:
            self._summarise_damage()
        return self.out

    def _summarise_damage(self) -> None:
        """Fold the skipped records into :attr:`LogContents.error`; a damaged log is not complete."""
        damaged = self.out.damaged
        if not damaged:
            return
        self.out.complete = False
        named = "; ".join(damaged[:_NAMED_DAMAGE])
        more = f"; and {len(damaged) - _NAMED_DAMAGE} more" if len(damaged) > _NAMED_DAMAGE else ""
        note = f"skipped {len(damaged)} damaged record{'s' if len(damaged) != 1 else ''} ({named}{more})"
        self.out.error = note if self.out.error is None else f"{self.out.error}; also {note}"

    def _record(self, opcode: int, pos: int, body: memoryview) -> Footer | None:
        """Apply one record; return the Footer if this is it."""
        if opcode == Opcode.MESSAGE:
            if len(body) < _MESSAGE_FIXED.size:
                raise _Broken(f"corrupt Message record at byte {pos}: {len(body)} bytes is too short")
            message = _read_message(body)
            self._message(message.channel_id, message.log_time, message.data, pos)  # _Damaged: skipped by run()
            if self.records is not None:
                self.records.messages.append(message)
            return None
        if opcode not in _PARSED and not (opcode == Opcode.SCHEMA and self.records is not None):
            return None  # schemas, indexes, statistics, unknown records: skipped by length
        stream = _ExactStream(BytesIO(body))
        if opcode == Opcode.HEADER:
            Header.read(stream)
        elif opcode == Opcode.SCHEMA:
            self._schema(Schema.read(stream))
        elif opcode == Opcode.CHANNEL:
            channel = Channel.read(stream)
            self.channels[channel.id] = channel
            if self.records is not None:
                self.records.channels.setdefault(channel.id, channel)
        elif opcode == Opcode.METADATA:
            record = Metadata.read(stream)
            if not isinstance(record.name, str) or not all(
                    isinstance(k, str) and isinstance(v, str) for k, v in record.metadata.items()):
                raise _Damaged(f"corrupt Metadata record at byte {pos}: names and values must be strings")
            self.out.metadata.setdefault(record.name, {}).update(record.metadata)
            if self.records is not None:
                self.records.metadata.append(record)
        elif opcode == Opcode.ATTACHMENT:
            try:
                attachment = Attachment.read(stream)
            except Exception as exc:
                name = _attachment_name(body)
                reason = f"corrupt Attachment record at byte {pos}: {type(exc).__name__}: {exc}"
                if name is not None:
                    self.out.damaged_attachments[name] = reason
                raise _Damaged(reason) from None
            used = stream.count
            (stored,) = struct.unpack_from("<I", body, used - 4)
            computed = zlib.crc32(body[: used - 4])
            if stored != 0 and stored != computed:
                reason = (f"corrupt Attachment record at byte {pos} ({attachment.name!r}): "
                          f"CRC mismatch (stored {stored:#010x}, computed {computed:#010x})")
                self.out.damaged_attachments[attachment.name] = reason
                raise _Damaged(reason)
            self.out.attachments[attachment.name] = attachment.data
            if self.records is not None:
                self.records.attachments.append(attachment)
        elif opcode == Opcode.CHUNK:
            for inner in _chunk_records(Chunk.read(stream), pos, self.out.damaged):
                if isinstance(inner, Channel):
                    self.channels[inner.id] = inner
                    if self.records is not None:
                        self.records.channels.setdefault(inner.id, inner)
                elif isinstance(inner, Schema):
                    self._schema(inner)
                elif isinstance(inner, Message):
                    try:
                        self._message(inner.channel_id, inner.log_time, inner.data, pos)
                    except _Damaged as damaged:  # one message lost, the rest of the chunk kept
                        self.out.damaged.append(str(damaged))
                        continue
                    if self.records is not None:
                        self.records.messages.append(inner)
        elif opcode == Opcode.DATA_END:
            stored = DataEnd.read(stream).data_section_crc
            computed = zlib.crc32(self.view[:pos])
            if stored != 0 and stored != computed and not self.out.damaged:  # else already reported
                raise _Broken(
                    f"corrupt data section: CRC mismatch at the DataEnd record at byte {pos} "
                    f"(stored {stored:#010x}, computed {computed:#010x})"
                )
        elif opcode == Opcode.FOOTER:
            return Footer.read(stream)
        return None

    def _schema(self, schema: Schema) -> None:
        if self.records is not None:
            self.records.schemas.setdefault(schema.id, schema)

    def _message(self, channel_id: int, log_time: int, payload: bytes, pos: int) -> None:
        channel = self.channels.get(channel_id)
        if channel is None:
            raise _Damaged(f"corrupt Message record at byte {pos}: unknown channel id {channel_id}")
        if not channel.topic.startswith(TOPIC_PREFIX):
            return
        try:
            event = Event.from_json(channel.topic, payload)
        except Exception as exc:
            raise _Damaged(
                f"corrupt Message record at byte {pos} on {channel.topic}: "
                f"bad JSON body ({type(exc).__name__}: {exc})"
            ) from None
        self.out.events.append((log_time, event))

    def _footer(self, footer: Footer, pos: int, end: int) -> None:
        size = len(self.data)
        if self.data_end is None:
            raise _Broken(f"corrupt file: Footer record at byte {pos} without a DataEnd record before it")
        start = footer.summary_start or pos
        if start != self.data_end:
            raise _Broken(
                f"corrupt Footer record at byte {pos}: summary start {start} is not the end of the "
                f"DataEnd record ({self.data_end})"
            )
        if footer.summary_crc != 0:
            computed = zlib.crc32(self.view[start : pos + _RECORD_PREFIX + _FOOTER_FIXED])
            if computed != footer.summary_crc:
                raise _Broken(
                    f"corrupt summary section (bytes {start}-{pos}): CRC mismatch "
                    f"(stored {footer.summary_crc:#010x}, computed {computed:#010x})"
                )
        tail = self.data[end:]
        if len(tail) < len(MAGIC) and MAGIC.startswith(tail):
            raise _Broken(f"truncated: the {size}-byte file ends inside the closing magic bytes at byte {end}")
        if tail[: len(MAGIC)] != MAGIC:
            raise _Broken(f"bad closing magic bytes at byte {end}")
        if len(tail) > len(MAGIC):
            raise _Broken(f"{len(tail) - len(MAGIC)} unexpected bytes after the closing magic at byte {end + len(MAGIC)}")
        self.out.complete = True


_PARSED = frozenset(
    {Opcode.HEADER, Opcode.CHANNEL, Opcode.METADATA, Opcode.ATTACHMENT, Opcode.CHUNK, Opcode.DATA_END, Opcode.FOOTER}
)


def read_log(path: str | Path, *, records: bool = False) -> LogContents:
    """Read a session log as far as it is intact.

    Args:
        path: The ``.mcap`` file.
        records: Also keep every schema, channel, message (all topics), metadata and attachment
            record in :attr:`LogContents.records`, to write the file again.

    Returns:
        Metadata, attachments and events recovered; ``complete``/``error`` say how the file ended.

    Raises:
        LogError: If the file does not exist, cannot be read, is empty or lacks the MCAP magic.
    """
    p = Path(path)
    return _Parser(str(p), _load(p), records).run()


def read_events(path: str | Path) -> list[Event]:
    """Return the events of a session log in file order (tolerant, like :func:`read_log`)."""
    return [event for _, event in read_log(path).events]
