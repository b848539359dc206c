"""``--live``: the recording's channels served on a local Foxglove WebSocket while the run goes.

:class:`LiveServer` starts foxglove-sdk's WebSocket server (``ws://127.0.0.1:8765`` by default;
in the Foxglove app: *Open connection* -> *Foxglove WebSocket*) and is a listener of a
:class:`pgswarm.telemetry.writer.TelemetryWriter`: every message written (same topics, same
``ros2msg`` / ``jsonschema`` schemas, the same CDR or JSON bytes) is also logged to a Foxglove
channel of the same name, so the live view and the file show the same thing. The server uses
its own foxglove ``Context``, so nothing else in the process logs into it.
"""

from __future__ import annotations

from typing import Any

from pgswarm.telemetry.writer import ChannelInfo

__all__ = ["DEFAULT_PORT", "LiveServer"]

DEFAULT_PORT = 8765
"""Foxglove's usual WebSocket port."""


class LiveServer:
    """A Foxglove WebSocket server fed with a writer's messages.

    host: the address to listen on (127.0.0.1: this machine only); port: 0 for any free port
    (see :attr:`port`).
    """

    def __init__(self, host: str = "127.0.0.1", port: int = DEFAULT_PORT, name: str = "pgswarm"):
        import foxglove

        self._foxglove = foxglove
        self.context = foxglove.Context()
        self.server = foxglove.start_server(name=name, host=host, port=port, context=self.context)
        self.host = host
        self._channels: dict[str, Any] = {}
        self.messages = 0

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return int(self.server.port)

    def __call__(self, info: ChannelInfo, data: bytes, log_time: int) -> None:
        """Log one message (a :data:`pgswarm.telemetry.writer.Listener`)."""
        channel = self._channels.get(info.topic)
        if channel is None:
            fg = self._foxglove
            schema = fg.Schema(
                name=info.schema, encoding=info.schema_encoding, data=info.schema_data
            )
            channel = self._channels[info.topic] = fg.Channel(
                info.topic, schema=schema, message_encoding=info.encoding, context=self.context
            )
        channel.log(data, log_time=log_time)
        self.messages += 1

    def stop(self) -> None:
        """Stop the server (clients are disconnected)."""
        self.server.stop()
