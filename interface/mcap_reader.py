"""Reading a run's MCAP file: decoded messages by topic suffix and time.

    for rec in read_messages("run.mcap", topics=["state/*"]):
        rec.suffix, rec.message["t"], rec.message["position_world"]

Works on a file whose writer died before finishing (the reader then scans it).
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from mcap.reader import make_reader

from . import topics
from .codec import unpack


@dataclass(frozen=True)
class Record:
    key: str  # full key expression
    suffix: str  # key after jettison/<run_id>/
    log_time_ns: int
    publish_time_ns: int
    sequence: int
    payload: bytes
    message: dict


def _suffix_of(key: str) -> str:
    parts = key.split("/", 2)
    return parts[2] if len(parts) == 3 and parts[0] == topics.ROOT else key


def read_messages(path: str | Path, topics_: Sequence[str] | None = None,
                  start_t: float | None = None, end_t: float | None = None) -> Iterator[Record]:
    """Messages in log-time order; `topics_` are suffix patterns (`state/*`, `**`);
    start_t/end_t filter on the simulation time `t` of each message."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        for _schema, channel, msg in reader.iter_messages(log_time_order=True):
            suffix = _suffix_of(channel.topic)
            if topics_ is not None and not any(topics.matches(p, suffix) for p in topics_):
                continue
            message = unpack(msg.data)
            t = message.get("t", 0.0)
            if (start_t is not None and t < start_t) or (end_t is not None and t > end_t):
                continue
            yield Record(channel.topic, suffix, msg.log_time, msg.publish_time, msg.sequence,
                         msg.data, message)


def read_metadata(path: str | Path) -> dict[str, dict[str, str]]:
    with open(path, "rb") as f:
        return {m.name: dict(m.metadata) for m in make_reader(f).iter_metadata()}


def read_scenario(path: str | Path) -> dict:
    return json.loads(read_metadata(path)["scenario"]["json"])


def is_complete(path: str | Path) -> bool:
    """True when the file has its summary (the writer finished) and its footer."""
    with open(path, "rb") as f:
        try:
            return make_reader(f).get_summary() is not None
        except Exception:  # a truncated file has no readable footer
            return False
