"""``coachbot recover``: rewrite a killed or damaged session log as a complete, indexed one.

Like the ``mcap recover`` command of the Go tool: every record that reads intact (read with the
tolerant reader, from the start of the file, up to the first break) is written again, chunked, with
message indexes and a summary (schemas, channels, chunk indexes, attachment and metadata indexes,
statistics). Channels, schemas, metadata, attachments and messages keep their content, times and
sequence numbers; schema and channel ids are renumbered by the writer. The output goes to a
temporary file beside it and replaces the target in one rename, so a failure never leaves half a
file, and the output may be the input itself (with ``--overwrite``).
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.writer import Writer

from coachbot.errors import LogError
from coachbot.session.reader import read_log
from coachbot.session.recorder import (
    CHUNK_SIZE,
    COMPRESSIONS,
    LIBRARY,
    PROFILE,
    _DATA_CRCS,
    check_log_path,
)


@dataclass
class RecoverReport:
    """What ``recover`` kept.

    Attributes:
        source: The file read.
        output: The file written.
        messages: Messages written (every topic).
        events: Of those, ``/coachbot/`` session events.
        channels: Channels written.
        attachments: Attachments written.
        metadata: Metadata records written.
        complete: The source had a valid footer (nothing was lost).
        error: Where and why reading the source stopped, if it did.
        dropped_messages: Messages skipped because their channel was never seen.
    """

    source: str
    output: str
    messages: int
    events: int
    channels: int
    attachments: int
    metadata: int
    complete: bool
    error: str | None
    dropped_messages: int = 0

    def to_json(self) -> dict[str, Any]:
        return dict(self.__dict__)


def recover_log(source: str | Path, output: str | Path, *, overwrite: bool = False,
                compression: str = "zstd") -> RecoverReport:
    """Write what is readable in ``source`` to ``output`` as a complete, indexed MCAP file.

    Raises:
        LogError: ``source`` is missing or not MCAP; ``output`` is a folder, or exists and not
            ``overwrite``; or it cannot be written.
    """
    source, output = Path(source), Path(output)
    try:
        check_log_path(output, overwrite=overwrite)
    except LogError as exc:
        raise LogError(f"-o {exc}") from None
    contents = read_log(source, records=True)
    records = contents.records
    assert records is not None  # asked for above
    folder = output.parent if str(output.parent) else Path(".")
    if not folder.is_dir():
        raise LogError(f"-o {output}: the folder {folder} does not exist")
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{output.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise LogError(f"-o {output}: cannot write there: {exc.strerror or exc}") from None
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as f:
            report = _write(f, contents, records, compression)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, output)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise LogError(f"-o {output}: cannot write the recovered log: {exc.strerror or exc}") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    report.source, report.output = str(source), str(output)
    return report


def _write(f, contents, records, compression: str) -> RecoverReport:
    writer = Writer(f, compression=COMPRESSIONS[compression], chunk_size=CHUNK_SIZE, **_DATA_CRCS)
    writer.start(profile=PROFILE, library=LIBRARY)
    for record in records.metadata:
        writer.add_metadata(record.name, dict(record.metadata))
    for a in records.attachments:
        writer.add_attachment(create_time=a.create_time, log_time=a.log_time, name=a.name,
                              media_type=a.media_type, data=bytes(a.data))
    schema_ids: dict[int, int] = {}
    channel_ids: dict[int, int] = {}

    def channel_for(old: int) -> int | None:
        if old in channel_ids:
            return channel_ids[old]
        channel = records.channels.get(old)
        if channel is None:
            return None
        schema_id = 0
        if channel.schema_id != 0:
            schema = records.schemas.get(channel.schema_id)
            if schema is None:
                return None  # a channel whose schema was lost cannot be written faithfully
            if schema.id not in schema_ids:
                schema_ids[schema.id] = writer.register_schema(schema.name, schema.encoding, bytes(schema.data))
            schema_id = schema_ids[schema.id]
        channel_ids[old] = writer.register_channel(channel.topic, channel.message_encoding, schema_id,
                                                   dict(channel.metadata))
        return channel_ids[old]

    written = dropped = events = 0
    for m in records.messages:
        channel_id = channel_for(m.channel_id)
        if channel_id is None:
            dropped += 1
            continue
        writer.add_message(channel_id, log_time=m.log_time, data=bytes(m.data), publish_time=m.publish_time,
                           sequence=m.sequence)
        written += 1
        events += records.channels[m.channel_id].topic.startswith("/coachbot/")
    writer.finish()
    return RecoverReport("", "", written, events, len(channel_ids), len(records.attachments), len(records.metadata),
                         contents.complete, contents.error, dropped)
