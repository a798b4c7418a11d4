"""Zenoh sessions as jettison uses them: peer mode on loopback, reliable, blocking.

Endpoints come from arguments or the environment:
  JETTISON_ZENOH_MODE     peer (default) or client
  JETTISON_ZENOH_CONNECT  comma-separated endpoints to connect to, e.g. tcp/127.0.0.1:7447
  JETTISON_ZENOH_LISTEN   comma-separated endpoints to listen on (default tcp/127.0.0.1:0)
  JETTISON_ZENOH_CONFIG   a Zenoh configuration file (JSON5, Zenoh's own format) to start
                          from: TLS certificates, access control, anything jettison does
                          not set itself (docs/examples/tls/ has one for each role)
Multicast scouting is off: processes find each other through the endpoints they
connect to, then by gossip. The link lease is short so that a dead peer's
liveliness token disappears within about a second.

The file is the base and jettison's own settings (jettison_settings(): mode, endpoints,
multicast scouting, lease, keep-alive) go on top, from the arguments and the variables
above. A file that sets one of them to another value is refused rather than silently
overridden: endpoints and mode belong in the variables, so that one file per role
serves on any host. Without the variable the config is exactly Zenoh's defaults plus
jettison's settings.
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


CONFIG_ENV = "JETTISON_ZENOH_CONFIG"


class ZenohConfigError(ValueError):
    """A Zenoh configuration file that cannot be used; the message names file and key."""


def endpoints_from_env(name: str) -> list[str]:
    value = os.environ.get(name, "")
    return [e.strip() for e in value.split(",") if e.strip()]


def jettison_settings(listen: list[str] | None, connect: list[str] | None,
                      mode: str | None) -> dict[str, object]:
    """The Zenoh keys jettison sets itself, with their values (arguments, then env)."""
    mode = mode or os.environ.get("JETTISON_ZENOH_MODE", "peer")
    listen = listen if listen is not None else (
        endpoints_from_env("JETTISON_ZENOH_LISTEN") or ["tcp/127.0.0.1:0"])
    connect = connect if connect is not None else endpoints_from_env("JETTISON_ZENOH_CONNECT")
    settings: dict[str, object] = {"mode": mode}
    if mode != "client":  # a client listens on nothing
        settings["listen/endpoints"] = listen
    settings["connect/endpoints"] = connect
    settings["scouting/multicast/enabled"] = False
    settings["transport/link/tx/lease"] = LEASE_MS
    settings["transport/link/tx/keep_alive"] = KEEP_ALIVE
    return settings


def config_file(path: str | os.PathLike | None) -> zenoh.Config:
    """Zenoh's configuration from `path` (or JETTISON_ZENOH_CONFIG), else Zenoh's defaults."""
    path = path if path is not None else os.environ.get(CONFIG_ENV) or None
    if path is None:
        return zenoh.Config()
    try:
        return zenoh.Config.from_file(str(path))
    except zenoh.ZError as err:
        raise ZenohConfigError(f"Zenoh configuration {path} ({CONFIG_ENV}): {err}") from None


def refuse_overrides(conf: zenoh.Config, settings: dict[str, object], path) -> None:
    """A file value of a jettison setting that differs from Zenoh's default (so the file
    set it) and from jettison's value would be lost without a word: say so instead."""
    defaults = zenoh.Config()
    for key, value in settings.items():
        given = json.loads(conf.get_json(key))
        if given != json.loads(defaults.get_json(key)) and given != value:
            raise ZenohConfigError(
                f"Zenoh configuration {path or os.environ.get(CONFIG_ENV)} sets {key} = "
                f"{json.dumps(given)}, but jettison sets {key} itself (here {json.dumps(value)}): "
                "remove it from the file and give mode and endpoints with JETTISON_ZENOH_MODE, "
                "JETTISON_ZENOH_CONNECT, JETTISON_ZENOH_LISTEN or --connect/--listen")


def make_config(listen: list[str] | None = None, connect: list[str] | None = None,
                mode: str | None = None, path: str | os.PathLike | None = None) -> zenoh.Config:
    """jettison's settings over the Zenoh configuration file `path` (or $JETTISON_ZENOH_CONFIG)."""
    conf = config_file(path)
    settings = jettison_settings(listen, connect, mode)
    refuse_overrides(conf, settings, path)
    for key, value in settings.items():
        conf.insert_json5(key, json.dumps(value))
    return conf


def open_session(listen: list[str] | None = None, connect: list[str] | None = None,
                 mode: str | None = None, path: str | os.PathLike | None = None) -> zenoh.Session:
    return zenoh.open(make_config(listen, connect, mode, path))


def declare_publisher(session: zenoh.Session, key: str) -> zenoh.Publisher:
    """Lockstep traffic must never be dropped: reliable and blocking (not Zenoh's DROP)."""
    return session.declare_publisher(
        key, congestion_control=zenoh.CongestionControl.BLOCK,
        reliability=zenoh.Reliability.RELIABLE)


def await_settled_links(session: zenoh.Session, quiet_s: float, at_most_s: float) -> None:
    """Wait until this session's set of directly linked peers has not changed for `quiet_s`
    (at most `at_most_s`). A newcomer to a running
    network opens its links to the peers one by one, by gossip, and Zenoh can lose a
    sample while they are being set up (a clearance monitor attached mid-run missed one
    step's states, between two it got)."""
    started = last_change = time.monotonic()
    peers = set(map(str, session.info.peers_zid()))
    while (now := time.monotonic()) - last_change < quiet_s and now - started < at_most_s:
        time.sleep(0.02)
        current = set(map(str, session.info.peers_zid()))
        if current != peers:
            peers, last_change = current, time.monotonic()


def free_tcp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def confirm_gone(session: zenoh.Session, key: str) -> bool:
    """True when the liveliness token `key` is still absent after CONFIRM_GONE_S."""
    time.sleep(CONFIRM_GONE_S)
    replies = session.liveliness().get(key, timeout=CONFIRM_GONE_S)
    return not any(reply.ok is not None for reply in replies)
