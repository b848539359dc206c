"""--live: a WebSocket client on localhost receives a running swarm's messages."""

from __future__ import annotations

import json
import struct
import threading
import time

from websockets.sync.client import connect

from pgswarm.runner import EventHook, RunOptions, build, loop, summarise
from pgswarm.telemetry.live import LiveServer
from pgswarm.telemetry.recorder import Recorder


class _Paced(EventHook):
    """Slows the run to ~1 ms a tick until the client has its message (so that the swarm is
    still running when the client subscribes), then lets it finish at full speed."""

    def __init__(self) -> None:
        self.received = threading.Event()

    def before_tick(self, run: object, now: int) -> None:
        if not self.received.is_set():
            time.sleep(0.001)


def test_a_client_receives_a_running_swarms_messages() -> None:
    server = LiveServer(port=0)
    try:
        built = build(
            RunOptions("brick_layering", world="flat", layout="physical", agents=3, max_ticks=3000)
        )
        recorder = Recorder(built, None, listeners=(server,))
        paced = _Paced()
        built.hooks += [recorder, paced]
        done: list[str] = []

        def run() -> None:
            outcome, ticks = loop(built)
            summarise(built, outcome, ticks)
            recorder.close(outcome, ticks)
            done.append(outcome)

        url = f"ws://127.0.0.1:{server.port}"
        with connect(
            url,
            subprotocols=["foxglove.sdk.v1", "foxglove.websocket.v1"],
            open_timeout=10,
            close_timeout=1,
        ) as ws:
            hello = json.loads(ws.recv(timeout=10))
            assert hello["op"] == "serverInfo"
            swarm = threading.Thread(target=run)
            swarm.start()
            channels: dict[str, dict] = {}
            while "/swarm/agents" not in channels or "/scene" not in channels:
                msg = json.loads(ws.recv(timeout=10))
                if msg["op"] == "advertise":
                    channels.update({c["topic"]: c for c in msg["channels"]})
            agents = channels["/swarm/agents"]
            assert (agents["encoding"], agents["schemaName"]) == ("json", "pgswarm.AgentStates")
            assert channels["/scene"]["schemaEncoding"] == "ros2msg"
            assert "MSG: foxglove_msgs/SceneEntity" in channels["/scene"]["schema"]
            ws.send(
                json.dumps(
                    {"op": "subscribe", "subscriptions": [{"id": 3, "channelId": agents["id"]}]}
                )
            )
            frame = ws.recv(timeout=10)
            while isinstance(frame, str):
                frame = ws.recv(timeout=10)
            paced.received.set()
            swarm.join(timeout=60)
        assert done  # the run ended by itself
        assert frame[0] == 0x01  # a message data frame
        sub, stamp = struct.unpack_from("<IQ", frame, 1)
        body = json.loads(frame[13:])
        assert sub == 3 and set(body["agents"]) == {"a0", "a1", "a2"}
        assert stamp == round(body["stamp"] * 1e9)
        assert server.messages == recorder.writer.messages > 0
    finally:
        server.stop()
