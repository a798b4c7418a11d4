"""The live view: serves the run over Foxglove's WebSocket server while it goes.

An observer (not in the lockstep; it writes nothing on the bus): it reads the bodies'
states, the loads, the events and the CFD's fields, converts each with the same
functions as `jettison export-foxglove` (jettison/tools/foxglove/convert.py: the
topics /tf, /bodies, /loads, /field/<source>/<name>, /events, the SDK's schemas) and
logs it to a `foxglove.start_server` server on a context of its own. A user opens
Foxglove (the app or app.foxglove.dev), connects to ws://127.0.0.1:PORT and watches.

- The server advertises the Time capability and broadcasts the simulation time, so
  that Foxglove's clock is the run's (log_time = t in ns, as in the export).
- Scales grow as the run goes: the arrows' length and the Cp colour range are the
  largest seen so far (the export knows the whole run; a live view cannot).
- A viewer that subscribes late gets the one-off messages again (the body meshes,
  the transforms of bodies that publish no state, the latest field snapshot).
- The runner hands `on_sample` the messages on its own thread; they only go onto a
  queue there, and a worker thread of ours decodes, converts and logs them, so that a
  large surface never holds up the runner (its statuses, its leave).
- A failure in the conversion is logged and the run goes on: a viewer must not stop
  a simulation.

Configured by the environment (the launcher sets it from `--live-port`, `--live-wait`):
  JETTISON_LIVE_HOST  the address to listen on (default 127.0.0.1: this machine only)
  JETTISON_LIVE_PORT  the port (default 8765, Foxglove's usual one)
  JETTISON_LIVE_WAIT  1: hold the run's start until a Foxglove client subscribes (at
                      most [run] join_timeout_s less 5 s, then it starts anyway)
"""

from __future__ import annotations

import logging
import os
import queue
import threading
import time
from dataclasses import dataclass
from importlib import metadata

import foxglove
from foxglove.websocket import Capability, ServerListener

from jettison.interface import messages
from jettison.interface.participant import Participant, ParticipantError, RunContext
from jettison.tools.foxglove.convert import (
    BASE_TOPICS,
    READ,
    Channels,
    Converter,
    ConvertOptions,
    Scales,
    time_ns,
)

log = logging.getLogger("jettison.live")

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
WAIT_MARGIN_S = 5.0  # the coordinator gives up on us after join_timeout_s: start before that
STOP = object()  # the worker's last item
RESEND = "resend"  # a viewer subscribed to a topic: its one-off messages again
# Messages held per viewer before the oldest is dropped (the SDK's default is 1024): a
# viewer busy drawing a surface keeps a few seconds of states.
BACKLOG = 8192
FLUSH_S = 0.3  # after the last message, before the server stops: let it reach the viewers


class LiveSettingsError(ValueError):
    """A JETTISON_LIVE_* variable that cannot be used; the message names it."""


@dataclass(frozen=True)
class LiveSettings:
    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT
    wait_for_viewer: bool = False

    @classmethod
    def from_env(cls, environ=os.environ) -> LiveSettings:
        raw = environ.get("JETTISON_LIVE_PORT", str(DEFAULT_PORT))
        try:
            port = int(raw)
        except ValueError:
            port = -1
        if not 0 <= port <= 65535:
            raise LiveSettingsError(f"JETTISON_LIVE_PORT = {raw!r}: must be a port number, 0 to 65535")
        wait = environ.get("JETTISON_LIVE_WAIT", "0")
        if wait not in ("0", "1"):
            raise LiveSettingsError(f"JETTISON_LIVE_WAIT = {wait!r}: must be 0 or 1")
        return cls(environ.get("JETTISON_LIVE_HOST", DEFAULT_HOST), port, wait == "1")


class _Viewers(ServerListener):
    """The server's callbacks (its own thread): they only queue and signal."""

    def __init__(self, inbox: queue.SimpleQueue):
        self.inbox = inbox
        self.subscribed = threading.Event()

    def on_subscribe(self, client, channel) -> None:
        self.inbox.put((RESEND, channel.topic))
        self.subscribed.set()

    def on_unsubscribe(self, client, channel) -> None:
        pass


class LiveServer(Channels):
    """The SDK's WebSocket server on a context of its own; every message logged also moves
    the viewers' clock to its simulation time (the Time capability)."""

    def __init__(self, settings: LiveSettings, listener: ServerListener, name: str):
        super().__init__(foxglove.Context())
        self.server = foxglove.start_server(name=name, host=settings.host, port=settings.port,
                                            capabilities=[Capability.Time], server_listener=listener,
                                            context=self.context, message_backlog_size=BACKLOG)
        self.host, self.clock_ns = settings.host, -1

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.server.port}"

    def write(self, topic: str, t: float, message) -> None:
        super().write(topic, t, message)
        if (ns := time_ns(t)) > self.clock_ns:
            self.clock_ns = ns
            self.server.broadcast_time(ns)

    def close(self) -> None:
        self.close_channels()
        self.server.stop()


class LiveView(Participant):
    reads = READ
    observer = True
    software = f"jettison live view (foxglove-sdk {metadata.version('foxglove-sdk')})"
    linger_s = 2.0  # the final status may overtake the last states: wait for them

    def __init__(self, settings: LiveSettings | None = None):
        self.settings = settings
        self.inbox: queue.SimpleQueue = queue.SimpleQueue()
        self.last_state_t = float("-inf")
        self.failures: dict[str, int] = {}  # topic suffix -> conversions that failed

    def setup(self, run: RunContext) -> None:
        self.run = run
        settings = self.settings or LiveSettings.from_env()
        self.viewers = viewers = _Viewers(self.inbox)
        try:
            self.server = LiveServer(settings, viewers, f"jettison {run.run_id}")
        except (OSError, RuntimeError) as err:
            raise ParticipantError(f"cannot serve the live view on {settings.host}:{settings.port}: {err}"
                                   ) from err
        for topic in BASE_TOPICS:  # advertised before the first message, so a viewer can subscribe
            self.server.open(topic)
        self.converter = Converter(run.scenario, self.server, Scales(), set(run.scenario["bodies"]),
                                   ConvertOptions(grow_scales=True))
        self.worker = threading.Thread(target=self._work, name="live-view", daemon=True)
        self.worker.start()
        log.info("live view: open Foxglove and connect to %s", self.server.url)
        if settings.wait_for_viewer:
            self._wait_for_viewer(viewers, run.scenario["run"]["join_timeout_s"])

    def _wait_for_viewer(self, viewers: _Viewers, join_timeout_s: float) -> None:
        wait_s = max(join_timeout_s - WAIT_MARGIN_S, 0.5 * join_timeout_s)
        log.info("live view: the run starts when a Foxglove client subscribes (at most %.0f s)", wait_s)
        if viewers.subscribed.wait(wait_s):
            log.info("live view: a viewer subscribed; the run may start")
        else:
            log.info("live view: no viewer within %.0f s; the run starts anyway", wait_s)

    def on_sample(self, suffix: str, payload: bytes) -> None:
        if suffix.startswith("state/"):  # small: the one decoded here, for settled()
            self.last_state_t = max(self.last_state_t, messages.decode(payload)["t"])
        self.inbox.put((suffix, payload))

    def settled(self) -> bool:
        return self.last_state_t >= self.run.t_end - 1e-9

    def _work(self) -> None:
        while (item := self.inbox.get()) is not STOP:
            what, data = item
            try:
                if what == RESEND:
                    self._resend(data)
                else:
                    self.converter.convert(what, messages.decode(data))
            except Exception as err:  # a viewer must not stop the run: say so once per topic
                self.failures[what] = self.failures.get(what, 0) + 1
                if self.failures[what] == 1:
                    log.exception("live view: %s could not be shown: %s", what, err)

    def _resend(self, topic: str) -> None:
        if topic in ("/bodies", "/tf"):
            self.converter.resend()
        elif topic in self.converter.last_field:
            t, update = self.converter.last_field[topic]
            self.server.write(topic, t, update)

    def teardown(self, status: str) -> None:
        if not hasattr(self, "worker"):
            return
        self.inbox.put(STOP)
        self.worker.join(timeout=10.0)
        time.sleep(FLUSH_S)
        self.server.close()
        if self.failures:
            log.warning("live view: messages not shown, per key: %s", self.failures)
