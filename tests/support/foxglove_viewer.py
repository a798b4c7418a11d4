"""A minimal Foxglove WebSocket client (the SDK's protocol, `foxglove.sdk.v1`) for tests:
it connects as the Foxglove app does, keeps the channels the server advertises,
subscribes to topics and collects their messages as (log_time, payload bytes).

The protocol (foxglove/ws-protocol): JSON text frames for control ("serverInfo",
"advertise", "unadvertise", "subscribe"); binary frames for data: opcode 1 = message
(u32 subscription id, u64 log time ns, payload), opcode 2 = time (u64 ns); little-endian.
"""

from __future__ import annotations

import json
import struct
import time
from collections import defaultdict

from websockets.sync.client import connect

SUBPROTOCOL = "foxglove.sdk.v1"


class Viewer:
    """`with Viewer(port) as viewer:` connects (retrying until the server listens)."""

    def __init__(self, port: int, connect_within_s: float = 60.0):
        self.port, self.connect_within_s = port, connect_within_s
        self.server_info: dict = {}
        self.channels: dict[str, dict] = {}  # topic -> advertised channel
        self.subscriptions: dict[int, str] = {}  # subscription id -> topic
        self.messages: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
        self.times: list[int] = []  # the server's broadcast clock, ns
        self.closed = False

    def pump(self, timeout_s: float) -> bool:
        """Take one frame (False when none came within the timeout or the server closed)."""
        try:
            frame = self.ws.recv(timeout=timeout_s)
        except TimeoutError:
            return False
        except Exception:  # the server went away: the run is over
            self.closed = True
            return False
        if isinstance(frame, str):
            self._control(json.loads(frame))
        elif frame[0] == 1:
            sub, log_time = struct.unpack_from("<IQ", frame, 1)
            self.messages[self.subscriptions[sub]].append((log_time, bytes(frame[13:])))
        elif frame[0] == 2:
            self.times.append(struct.unpack_from("<Q", frame, 1)[0])
        return True

    def _control(self, message: dict) -> None:
        if message["op"] == "serverInfo":
            self.server_info = message
        elif message["op"] == "advertise":
            for channel in message["channels"]:
                self.channels[channel["topic"]] = channel

    def until(self, condition, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while not condition():
            if self.closed or time.monotonic() > deadline:
                return False
            self.pump(min(0.2, max(deadline - time.monotonic(), 0.01)))
        return True

    def subscribe(self, topic: str) -> None:
        sub = len(self.subscriptions) + 1
        self.subscriptions[sub] = topic
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": sub, "channelId": self.channels[topic]["id"]}]}))

    def drain(self, timeout_s: float) -> None:
        """Everything until the server closes (or `timeout_s` passes)."""
        self.until(lambda: False, timeout_s)

    def __enter__(self) -> Viewer:
        deadline = time.monotonic() + self.connect_within_s
        while True:
            try:
                self._connecting = connect(f"ws://127.0.0.1:{self.port}", subprotocols=[SUBPROTOCOL],
                                           max_queue=None, open_timeout=5.0)
                self.ws = self._connecting.__enter__()
                return self
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)

    def __exit__(self, *exc) -> None:
        self._connecting.__exit__(*exc)
