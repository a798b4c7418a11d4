"""Zenoh sessions as jettison uses them: peer mode on loopback, reliable, blocking.

Endpoints come from arguments or the environment:
  JETTISON_ZENOH_MODE     peer (default) or client
  JETTISON_ZENOH_CONNECT  comma-separated endpoints to connect to, e.g. tcp/127.0.0.1:7447
  JETTISON_ZENOH_LISTEN   comma-separated endpoints to listen on (default tcp/127.0.0.1:0)
Multicast scouting is off: processes find each other through the endpoints they
connect to, then by gossip. The link lease is short so that a dead peer's
liveliness token disappears within about a second.
"""

from __future__ import annotations

import json
import os
import socket
import time

import zenoh

LEASE_MS = 1000
KEEP_ALIVE = 4  # keep-alive messages per lease
# A token can vanish for a moment while Zenoh replaces a link (seen once in ~25 runs
# through a router): a disappearance counts only if it lasts this long.
CONFIRM_GONE_S = 0.5


def endpoints_from_env(name: str) -> list[str]:
    value = os.environ.get(name, "")
    return [e.strip() for e in value.split(",") if e.strip()]


def make_config(listen: list[str] | None = None, connect: list[str] | None = None,
                mode: str | None = None) -> zenoh.Config:
    mode = mode or os.environ.get("JETTISON_ZENOH_MODE", "peer")
    listen = listen if listen is not None else (
        endpoints_from_env("JETTISON_ZENOH_LISTEN") or ["tcp/127.0.0.1:0"])
    connect = connect if connect is not None else endpoints_from_env("JETTISON_ZENOH_CONNECT")
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps(mode))
    if mode != "client":
        conf.insert_json5("listen/endpoints", json.dumps(listen))
    conf.insert_json5("connect/endpoints", json.dumps(connect))
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("transport/link/tx/lease", str(LEASE_MS))
    conf.insert_json5("transport/link/tx/keep_alive", str(KEEP_ALIVE))
    return conf


def open_session(listen: list[str] | None = None, connect: list[str] | None = None,
                 mode: str | None = None) -> zenoh.Session:
    return zenoh.open(make_config(listen, connect, mode))


def declare_publisher(session: zenoh.Session, key: str) -> zenoh.Publisher:
    """Lockstep traffic must never be dropped: reliable and blocking (not Zenoh's DROP)."""
    return session.declare_publisher(
        key, congestion_control=zenoh.CongestionControl.BLOCK,
        reliability=zenoh.Reliability.RELIABLE)


def free_tcp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def confirm_gone(session: zenoh.Session, key: str) -> bool:
    """True when the liveliness token `key` is still absent after CONFIRM_GONE_S."""
    time.sleep(CONFIRM_GONE_S)
    replies = session.liveliness().get(key, timeout=CONFIRM_GONE_S)
    return not any(reply.ok is not None for reply in replies)
