"""Write a session as an indexed MCAP log that survives the process being killed.

The file is *chunked, one chunk per turn*: the messages of a turn collect in memory and
:meth:`SessionRecorder.flush` (which the runner calls at the end of every turn) closes the chunk,
compressed with zstd, writes it with its message indexes, and hands the bytes to the OS. So after a
flush every completed turn is in the OS page cache and stays readable even if the process is killed
with SIGKILL (no fsync: a power cut may still lose it); a kill loses at most the turn in progress,
which was never flushed. Session metadata and attachments are written first, right after the MCAP
header and outside any chunk, so even a truncated file carries them. :meth:`SessionRecorder.close`
appends the summary: schemas, channels, chunk indexes, attachment and metadata indexes,
statistics and summary offsets, so indexed readers (``McapIndexedReader``, ``mcap``'s seeking
reader) find every message without scanning. A killed log has no summary; ``coachbot recover``
rewrites it with one.

Layout: one Metadata record ``"coachbot"``; one Attachment per supplied file; per event kind one
JSON Schema (``coachbot.<kind>``, encoding ``jsonschema``) and one channel (topic
``/coachbot/<kind>``, message encoding ``json``); one Message per event. Other channels (the
Foxglove views of :mod:`coachbot.session.foxglove`) are added with :meth:`SessionRecorder.write_message`.

``chunked=False`` writes the previous layout (every record straight to the file, no indexes); it is
kept as the baseline of ``coachbot bench log`` and because old logs in that layout must still read.
"""

from __future__ import annotations

import inspect
import json
import os
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import BinaryIO

from mcap.writer import CompressionType, Writer

from coachbot.errors import LogError
from coachbot.session.events import TOPIC_PREFIX, Event, schema_for

#: Name of the Metadata record holding the session's metadata.
METADATA_NAME = "coachbot"
SCHEMA_ENCODING = "jsonschema"
MESSAGE_ENCODING = "json"
PROFILE = ""
LIBRARY = "coachbot"
#: Chunk compressions: zstd (the default, see docs/logs.md for the measurements), lz4, none.
COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
#: A chunk closes at every flush; one bigger than this (a huge turn) closes early.
CHUNK_SIZE = 4 * 1024 * 1024

# A CRC over the data section (checked by the reader at DataEnd) costs one crc32 per record.
# Older mcap releases lack the option; the reader then skips the check (the CRC field is 0).
_DATA_CRCS = (
    {"enable_data_crcs": True} if "enable_data_crcs" in inspect.signature(Writer.__init__).parameters else {}
)


#: The longest file name (bytes) most file systems take; a longer --log is refused up front.
MAX_NAME_BYTES = 255
#: fsync the file at close (a power cut after a session ends loses nothing). Per turn it is not done:
#: see docs/logs.md for the measured cost.
FSYNC_ON_CLOSE = True


def media_type_for(name: str) -> str:
    """Return the attachment media type for a file name (TOML or opaque bytes)."""
    return "application/toml" if name.lower().endswith(".toml") else "application/octet-stream"


def check_log_path(path: str | Path, *, overwrite: bool = False) -> Path:
    """Check a new session log can be written at ``path``, before a session starts.

    Raises:
        LogError: If ``path`` is a folder, or a file is already there and ``overwrite`` is false
            (a log is research data: it is never replaced silently).
    """
    if str(path) == "":
        raise LogError("empty path; expected a file path for the session log, e.g. logs/session.mcap")
    path = Path(path)
    if len(os.fsencode(path.name)) > MAX_NAME_BYTES:
        raise LogError(f"{path.name[:40]}...: the file name is {len(os.fsencode(path.name))} bytes long; "
                       f"expected at most {MAX_NAME_BYTES} (the file system's limit)")
    if path.is_dir():
        raise LogError(f"{path}: is a folder; expected a file path for the session log, e.g. {path / 'session.mcap'}")
    folder = path.parent
    while not folder.exists() and folder != folder.parent:  # the nearest folder that exists must be a folder
        folder = folder.parent
    if folder.exists() and not folder.is_dir():
        raise LogError(f"{path}: {folder} is a file, not a folder; expected a file path in a folder")
    if folder.is_dir() and not os.access(folder, os.W_OK | os.X_OK):
        raise LogError(f"{path}: cannot write in the folder {folder} (permission denied)")
    if path.exists() and not path.is_file():  # a FIFO or a device: never opened, never unlinked by --overwrite
        raise LogError(f"{path}: not a regular file (a FIFO, socket or device); expected a file path for the log")
    if path.exists() and not overwrite:
        raise LogError(f"{path}: a file is already there; refusing to overwrite it "
                       "(give a new path, or --overwrite to replace it)")
    return path


def _check_metadata(metadata: dict[str, str]) -> None:
    for key, value in metadata.items():
        if not isinstance(key, str) or not isinstance(value, str):
            raise TypeError(
                f"session metadata must map str to str; got {key!r}: {value!r} "
                f"({type(key).__name__} -> {type(value).__name__})"
            )


class SessionRecorder:
    """Append-only MCAP recorder for one session.

    Args:
        path: The ``.mcap`` file to create.
        overwrite: Replace a file already at ``path`` (otherwise that is an error).
        metadata: String-to-string session facts (scenario, domain, seed, condition, version),
            stored as the Metadata record named ``"coachbot"``.
        attachments: Optional name -> bytes files to embed (e.g. the domain TOML).
        chunked: One chunk per flush with message indexes and a full summary (default); False
            writes the old unchunked layout (no indexes), kept as a benchmark baseline.
        compression: Chunk compression, ``"zstd"`` (default), ``"lz4"`` or ``"none"``.
        start_time_ns: Log time of the attachments: the session clock's start (default: now).

    Attributes:
        path: The file being written.

    Raises:
        TypeError: If ``metadata`` is not string-to-string.
        ValueError: An unknown ``compression``.
        LogError: If ``path`` exists (and not ``overwrite``), is a folder, or cannot be created.

    Example:
        >>> with SessionRecorder("s.mcap", metadata={"seed": "1"}) as rec:  # doctest: +SKIP
        ...     rec.write(Event("user_turn", 1, {"kind": "tick"}), log_time_ns=1)
        ...     rec.flush()
    """

    def __init__(
        self,
        path: str | Path,
        *,
        metadata: dict[str, str],
        attachments: dict[str, bytes] | None = None,
        overwrite: bool = False,
        chunked: bool = True,
        compression: str = "zstd",
        start_time_ns: int | None = None,
    ) -> None:
        _check_metadata(metadata)
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {sorted(COMPRESSIONS)}, got {compression!r}")
        self.path = check_log_path(path, overwrite=overwrite)
        try:  # "x": even a file that appeared since the check is not replaced
            self._file: BinaryIO = open(self.path, "wb" if overwrite else "xb")
        except FileExistsError:
            raise LogError(f"{self.path}: a file is already there; refusing to overwrite it") from None
        except OSError as exc:
            raise LogError(f"{self.path}: cannot create the session log: {exc.strerror or exc}") from exc
        self._closed = False
        self._channels: dict[str, int] = {}  # topic -> channel id
        self._schemas: dict[str, int] = {}  # schema name -> schema id
        self._sequence: dict[int, int] = {}  # channel id -> next sequence number
        try:
            self._writer = Writer(
                self._file,
                use_chunking=chunked,  # unchunked: each record goes straight to the file object
                compression=COMPRESSIONS[compression] if chunked else CompressionType.NONE,
                # a chunk closes at every flush (the end of a turn); this only splits a huge turn
                chunk_size=CHUNK_SIZE,
                **_DATA_CRCS,
            )
            self._writer.start(profile=PROFILE, library=LIBRARY)
            self._writer.add_metadata(METADATA_NAME, dict(metadata))
            now = time.time_ns() if start_time_ns is None else int(start_time_ns)
            for name, data in (attachments or {}).items():
                self._writer.add_attachment(
                    create_time=0, log_time=now, name=name, media_type=media_type_for(name), data=bytes(data)
                )
            self.flush()
        except BaseException:
            self._closed = True
            self._file.close()
            raise

    def _channel(self, topic: str, schema_name: str, schema: Callable[[], bytes]) -> int:
        channel_id = self._channels.get(topic)
        if channel_id is None:
            schema_id = self._schemas.get(schema_name)
            if schema_id is None:
                schema_id = self._writer.register_schema(name=schema_name, encoding=SCHEMA_ENCODING, data=schema())
                self._schemas[schema_name] = schema_id
            channel_id = self._writer.register_channel(
                topic=topic, message_encoding=MESSAGE_ENCODING, schema_id=schema_id
            )
            self._channels[topic] = channel_id
            self._sequence[channel_id] = 0
        return channel_id

    def _add(self, channel_id: int, data: bytes, log_time_ns: int) -> None:
        if self._closed:
            raise ValueError(f"{self.path}: session recorder is closed")
        sequence = self._sequence[channel_id]
        self._sequence[channel_id] = sequence + 1
        self._writer.add_message(
            channel_id=channel_id,
            log_time=log_time_ns,
            data=data,
            publish_time=log_time_ns,
            sequence=sequence & 0xFFFFFFFF,
        )

    def write(self, event: Event, log_time_ns: int) -> None:
        """Append one event.

        The first event of a kind also writes its Schema and Channel records. The message's
        log and publish time are ``log_time_ns``; its sequence number counts from 0 per channel.
        The bytes reach the file object immediately; call :meth:`flush` to hand them to the OS.

        Args:
            event: The event to record.
            log_time_ns: Timestamp in nanoseconds (non-negative, fits in 64 bits).

        Raises:
            ValueError: If the recorder is closed.
        """
        if self._closed:
            raise ValueError(f"{self.path}: session recorder is closed")
        kind = event.kind
        channel_id = self._channel(
            event.topic, f"coachbot.{kind}",
            lambda: json.dumps(schema_for(kind), sort_keys=True, separators=(",", ":")).encode())
        self._add(channel_id, event.to_json(), log_time_ns)

    def write_message(self, topic: str, schema_name: str, schema: bytes, data: bytes, log_time_ns: int) -> None:
        """Append one JSON message on another channel (e.g. ``foxglove.Log`` on ``/dialogue``).

        The first message on ``topic`` registers its channel, and the schema ``schema_name``
        (JSON Schema bytes ``schema``) if no channel used it yet. Log and publish time are
        ``log_time_ns``. Topics under ``/coachbot/`` are reserved for events (:meth:`write`).

        Raises:
            ValueError: If the recorder is closed, or ``topic`` is an event topic.
        """
        if topic.startswith(TOPIC_PREFIX):
            raise ValueError(f"{topic}: topics under {TOPIC_PREFIX} hold session events; use write()")
        self._add(self._channel(topic, schema_name, lambda: schema), data, log_time_ns)

    def flush(self) -> None:
        """Close the chunk of this turn and hand everything written so far to the OS (no fsync).

        After this returns, a SIGKILL of the process loses nothing already written.

        Raises:
            LogError: The write failed (e.g. the disk is full); the turns flushed before are kept.
        """
        if not self._closed:
            try:
                self._writer.flush()
                self._file.flush()
            except OSError as exc:
                self._fail(exc)

    def _fail(self, exc: OSError) -> None:
        """A write failed: close the file as it is (what was flushed stays readable) and say so."""
        self._closed = True
        try:
            self._file.close()
        except OSError:
            pass
        raise LogError(f"{self.path}: cannot write the session log: {exc.strerror or exc}; the turns written "
                       "before are kept (coachbot recover can index them)") from None

    def close(self) -> None:
        """Write the summary and footer, fsync, and close the file. Safe to call more than once.

        Raises:
            LogError: The write failed (e.g. the disk is full); the turns flushed before are kept.
        """
        if self._closed:
            return
        self._closed = True
        try:
            self._writer.finish()
            self._file.flush()
            if FSYNC_ON_CLOSE:
                os.fsync(self._file.fileno())
        except OSError as exc:
            self._fail(exc)
        finally:
            if not self._file.closed:
                self._file.close()

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has been called."""
        return self._closed

    def __enter__(self) -> "SessionRecorder":
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
