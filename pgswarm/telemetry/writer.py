"""One MCAP file of ROS 2 (CDR) and JSON channels, chunked, indexed and crash-safe.

:class:`TelemetryWriter` writes through mcap-ros2-support's writer (profile ``ros2``, schemas
``ros2msg`` with the full concatenated definitions of :func:`pgswarm.telemetry.schemas.
ros2_definition`) and adds JSON channels (``jsonschema``) for the swarm's own data. Log and
publish times are simulated time [ns since the run started].

Crash safety: the file is written with unbuffered OS writes, and the MCAP writer only writes a
chunk when it is complete (``chunk_size`` bytes of messages, zstd-compressed). A process killed
with SIGKILL therefore leaves the header and every finished chunk on disk, readable by
:func:`pgswarm.telemetry.reader.read_messages` (it scans records and stops at the torn end); at
most the unfinished chunk is lost. :meth:`TelemetryWriter.finish` writes the last chunk, a
``pgswarm.run_end`` metadata record (``complete: true|false``), the summary and the footer.

Every message written can also go to listeners (:meth:`TelemetryWriter.add_listener`, e.g. the
live Foxglove server) as the same encoded bytes.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import IO, Any, cast

from mcap.records import Schema
from mcap.well_known import SchemaEncoding
from mcap.writer import CompressionType
from mcap_ros2._dynamic import EncoderFunction, serialize_dynamic
from mcap_ros2.writer import Writer as Ros2Writer

from pgswarm.errors import PgswarmError
from pgswarm.telemetry.fastcdr import FAST_ENCODERS
from pgswarm.telemetry.ros import to_ns
from pgswarm.telemetry.schemas import json_schema_bytes, ros2_definition

__all__ = ["ChannelInfo", "Listener", "TelemetryWriter", "TelemetryWriterError"]

DEFAULT_CHUNK_SIZE = 256 * 1024
"""Bytes of (uncompressed) messages per chunk: what a SIGKILL may lose at most."""


class TelemetryWriterError(PgswarmError):
    """A message the writer cannot encode, or a write after :meth:`TelemetryWriter.finish`."""


class ChannelInfo:
    """One channel as listeners see it: topic, message encoding ('cdr' or 'json'), schema name,
    schema encoding ('ros2msg' or 'jsonschema') and schema bytes."""

    __slots__ = ("encoding", "schema", "schema_data", "schema_encoding", "topic")

    def __init__(
        self, topic: str, encoding: str, schema: str, schema_encoding: str, schema_data: bytes
    ):
        self.topic = topic
        self.encoding = encoding
        self.schema = schema
        self.schema_encoding = schema_encoding
        self.schema_data = schema_data


Listener = Callable[[ChannelInfo, bytes, int], None]
"""Called with (channel, encoded message, log time [ns]) for every message written."""


class _SyncFile:
    """A write-only file whose every write goes to the OS at once (no user-space buffer), so
    what the MCAP writer has written survives the process being killed."""

    def __init__(self, path: Path):
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        self._pos = 0

    def write(self, data: bytes | bytearray | memoryview) -> int:
        view = memoryview(data)
        while view:
            n = os.write(self._fd, view)
            view = view[n:]
            self._pos += n
        return len(data)

    def tell(self) -> int:
        return self._pos

    def flush(self) -> None:
        pass

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1


class _NullFile:
    """Counts what would be written and keeps nothing (a writer that only feeds listeners)."""

    def __init__(self) -> None:
        self._pos = 0

    def write(self, data: bytes | bytearray | memoryview) -> int:
        self._pos += len(data)
        return len(data)

    def tell(self) -> int:
        return self._pos

    def flush(self) -> None:
        pass

    def close(self) -> None:
        pass


class _Writer(Ros2Writer):
    """mcap-ros2-support's writer, with JSON channels and the encoded bytes handed back."""

    def __init__(self, output: _SyncFile | _NullFile, chunk_size: int):
        super().__init__(
            cast(IO[Any], output), chunk_size=chunk_size, compression=CompressionType.ZSTD
        )
        self._encoders_by_name: dict[str, EncoderFunction] = {}

    def encode(self, schema: Schema, message: Any) -> bytes:
        """CDR bytes of ``message`` (a dict) for a ros2msg schema (the hand-written encoder of
        :mod:`pgswarm.telemetry.fastcdr` where one covers it: the same bytes, faster)."""
        fast = FAST_ENCODERS.get(schema.name)
        if fast is not None:
            out = fast(message)
            if out is not None:
                return out
        encoder = self._encoders.get(schema.id)
        if encoder is None:
            types = serialize_dynamic(schema.name, schema.data.decode())
            encoder = self._encoders[schema.id] = types[schema.name]
        return bytes(encoder(message))

    def register_json(self, name: str) -> int:
        return self._writer.register_schema(
            name, SchemaEncoding.JSONSchema, json_schema_bytes(name)
        )

    def register_channel(self, topic: str, encoding: str, schema_id: int) -> int:
        return self._writer.register_channel(
            topic=topic, message_encoding=encoding, schema_id=schema_id
        )

    def add(self, channel_id: int, log_time: int, data: bytes, sequence: int) -> None:
        self._writer.add_message(
            channel_id=channel_id,
            log_time=log_time,
            publish_time=log_time,
            sequence=sequence,
            data=data,
        )


class TelemetryWriter:
    """An MCAP recording (see the module doc).

    Args:
        path: the ``.mcap`` file (created or truncated), or None to keep nothing (the messages
            only go to the listeners).
        chunk_size: bytes of messages per chunk (what a crash may lose at most).
        info: metadata written at the start as the ``pgswarm.run`` record (values as JSON).
    """

    def __init__(
        self,
        path: str | Path | None,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        info: Mapping[str, Any] | None = None,
    ):
        self.path = None if path is None else Path(path)
        self._file: _SyncFile | _NullFile = (
            _NullFile() if self.path is None else _SyncFile(self.path)
        )
        self._w = _Writer(self._file, chunk_size)
        self._ros_schemas: dict[str, Schema] = {}
        self._json_schemas: dict[str, int] = {}
        self._channels: dict[str, tuple[int, ChannelInfo, Schema | None]] = {}
        self._seq: dict[str, int] = {}
        self._listeners: list[Listener] = []
        self.finished = False
        self.messages = 0
        """Messages written so far."""
        if info is not None:
            self.metadata("pgswarm.run", info)

    # ------------------------------------------------------------------ channels

    @property
    def channels(self) -> list[ChannelInfo]:
        """The channels registered so far, in order."""
        return [c for _, c, _ in self._channels.values()]

    def add_listener(self, listener: Listener) -> None:
        """Also hand every later message to ``listener`` (channels registered before are
        announced to it on their next message, as :class:`ChannelInfo`)."""
        self._listeners.append(listener)

    def _channel(
        self, topic: str, encoding: str, schema: str
    ) -> tuple[int, ChannelInfo, Schema | None]:
        known = self._channels.get(topic)
        if known is not None:
            if known[1].schema != schema:
                raise TelemetryWriterError(
                    f"topic {topic!r} already carries {known[1].schema}, not {schema}"
                )
            return known
        if encoding == "cdr":
            ros = self._ros_schemas.get(schema)
            if ros is None:
                ros = self._ros_schemas[schema] = self._w.register_msgdef(
                    schema, ros2_definition(schema)
                )
            cid = self._w.register_channel(topic, "cdr", ros.id)
            info = ChannelInfo(topic, "cdr", schema, SchemaEncoding.ROS2, ros.data)
            entry: tuple[int, ChannelInfo, Schema | None] = (cid, info, ros)
        else:
            sid = self._json_schemas.get(schema)
            if sid is None:
                sid = self._json_schemas[schema] = self._w.register_json(schema)
            cid = self._w.register_channel(topic, "json", sid)
            info = ChannelInfo(
                topic, "json", schema, SchemaEncoding.JSONSchema, json_schema_bytes(schema)
            )
            entry = (cid, info, None)
        self._channels[topic] = entry
        self._seq[topic] = 0
        return entry

    # ------------------------------------------------------------------ messages

    def ros2(self, topic: str, type_name: str, message: Mapping[str, Any], stamp: float) -> None:
        """Write a ROS 2 message (a dict of the shipped type ``type_name``, e.g.
        ``nav_msgs/msg/Odometry``) at simulated time ``stamp`` [s]."""
        cid, info, schema = self._channel(topic, "cdr", type_name)
        assert schema is not None
        try:
            data = self._w.encode(schema, message)
        except Exception as exc:  # the encoder raises plain errors on a bad field
            raise TelemetryWriterError(
                f"cannot encode a {type_name} on {topic}: {type(exc).__name__}: {exc}"
            ) from exc
        self._add(cid, info, data, stamp)

    def json(self, topic: str, schema: str, message: Mapping[str, Any], stamp: float) -> None:
        """Write a JSON message of the swarm schema ``schema`` (pgswarm.*) at ``stamp`` [s].
        Floats are written with ``repr`` precision, so they read back bit for bit."""
        cid, info, _ = self._channel(topic, "json", schema)
        self._add(cid, info, json.dumps(message, separators=(",", ":")).encode(), stamp)

    def _add(self, cid: int, info: ChannelInfo, data: bytes, stamp: float) -> None:
        if self.finished:
            raise TelemetryWriterError(f"{self.path}: write after finish ({info.topic})")
        log_time = max(0, to_ns(stamp))
        seq = self._seq[info.topic]
        self._seq[info.topic] = seq + 1
        self._w.add(cid, log_time, data, seq)
        self.messages += 1
        for listener in self._listeners:
            listener(info, data, log_time)

    def metadata(self, name: str, data: Mapping[str, Any]) -> None:
        """A metadata record ``name``; every value is JSON text (strings quoted), so a reader
        gets the values back with ``json.loads``."""
        self._w.add_metadata(name, {k: json.dumps(v) for k, v in data.items()})

    def finish(self, complete: bool = True, **end: Any) -> None:
        """Close the file: a ``pgswarm.run_end`` metadata record (``complete`` plus ``end``),
        the last chunk, summary and footer. Idempotent."""
        if self.finished:
            return
        self.metadata("pgswarm.run_end", {"complete": complete, **end})
        self._w.finish()
        self._file.close()
        self.finished = True
