"""Read an MCAP recording record by record, whole or torn (a killed run), any writer's.

:func:`read_messages` scans the file from the start with mcap's stream reader (no summary or
footer needed): every message of every complete chunk is yielded, decoded (ROS 2 CDR through
mcap-ros2-support's decoder and the schema in the file; JSON with :func:`json.loads`), in file
order; a file that ends inside a record (the unfinished chunk of a run killed with SIGKILL)
ends the scan there and :attr:`Scan.truncated` says so. Works for files from
:class:`pgswarm.telemetry.writer.TelemetryWriter`, rosbag2 and the ``rosbags`` library alike.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.exceptions import McapError
from mcap.records import Channel, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory

from pgswarm.errors import InputError

__all__ = ["Record", "Scan", "read_messages", "scan"]

_MAGIC = b"\x89MCAP0\r\n"


@dataclass(frozen=True)
class Record:
    """One message: topic, schema name (e.g. ``nav_msgs/msg/Odometry``, ``pgswarm.Tokens``),
    message encoding ('cdr', 'json', ...), log time [ns], raw bytes and the decoded value (an
    object with attributes for CDR, a dict for JSON, None when not decoded)."""

    topic: str
    schema: str
    encoding: str
    log_time: int
    data: bytes
    value: Any

    @property
    def stamp(self) -> float:
        """Log time [s]."""
        return self.log_time * 1e-9


@dataclass
class Scan:
    """What a scan found besides the messages: channels by topic (schema name, encoding),
    metadata records by name, whether the file ended early (no footer: killed or still being
    written) and the scan's error text if it stopped at a torn record."""

    channels: dict[str, tuple[str, str]] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    truncated: bool = True
    error: str | None = None


def _decoder(schema: Schema | None, encoding: str) -> Callable[[bytes], Any] | None:
    if encoding == "json":
        return lambda data: json.loads(data)
    if encoding == "cdr" and schema is not None:
        return DecoderFactory().decoder_for(encoding, schema)
    return None


def read_messages(
    path: str | Path,
    topics: Iterable[str] | None = None,
    decode: bool = True,
    scan_info: Scan | None = None,
) -> Iterator[Record]:
    """The messages of ``path`` in file order (see the module doc).

    topics: only these topics (None: all); decode: decode values (False: ``value`` None);
    scan_info: filled with channels, metadata and the truncation state as the scan goes.

    Raises:
        InputError: the file cannot be opened or does not start as an MCAP file.
    """
    info = scan_info if scan_info is not None else Scan()
    wanted = None if topics is None else set(topics)
    try:
        stream = open(path, "rb")  # noqa: SIM115 - closed in finally
    except OSError as exc:
        raise InputError(f"cannot read the recording: {exc.strerror}", path) from None
    if stream.read(len(_MAGIC)) != _MAGIC:
        stream.close()
        raise InputError("not an MCAP file (no MCAP magic at its start)", path)
    stream.seek(0)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    decoders: dict[int, Callable[[bytes], Any] | None] = {}
    try:
        reader = StreamReader(stream, validate_crcs=False)
        records = reader.records
        while True:
            try:
                record = next(records)
            except StopIteration:
                break
            except (McapError, struct.error, EOFError, ValueError) as exc:
                info.error = f"{type(exc).__name__}: {exc}".strip(": ")
                break
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
                schema = schemas.get(record.schema_id)
                info.channels[record.topic] = (
                    "" if schema is None else schema.name,
                    record.message_encoding,
                )
            elif isinstance(record, Metadata):
                info.metadata[record.name] = dict(record.metadata)
            elif isinstance(record, Footer):
                info.truncated = False
            elif isinstance(record, Message):
                ch = channels.get(record.channel_id)
                if ch is None or (wanted is not None and ch.topic not in wanted):
                    continue
                schema = schemas.get(ch.schema_id)
                value = None
                if decode:
                    if ch.id not in decoders:
                        decoders[ch.id] = _decoder(schema, ch.message_encoding)
                    fn = decoders[ch.id]
                    value = None if fn is None else fn(record.data)
                yield Record(
                    topic=ch.topic,
                    schema="" if schema is None else schema.name,
                    encoding=ch.message_encoding,
                    log_time=record.log_time,
                    data=bytes(record.data),
                    value=value,
                )
    finally:
        stream.close()


def scan(path: str | Path) -> tuple[Scan, list[Record]]:
    """Every message of ``path`` undecoded, with the scan's channels and metadata."""
    info = Scan()
    records = list(read_messages(path, decode=False, scan_info=info))
    return info, records
