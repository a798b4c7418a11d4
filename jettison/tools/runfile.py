"""Raw access to a run's MCAP file: channels, counts and records without decoding.

The tools that must not change a byte (replay) or only count (inspect) read the
file here; the ones that need values use jettison.interface.mcap_reader.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from mcap.reader import make_reader

from jettison.interface import topics
from jettison.interface.mcap_reader import iter_records, read_metadata, usable, warn_damage, warn_skipped


class RunFileError(ValueError):
    """A file that is not a readable jettison run; the message names the file."""


@dataclass(frozen=True)
class RawRecord:
    topic: str  # the full key, jettison/<run_id>/<suffix>
    suffix: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


def split_key(key: str) -> tuple[str, str]:
    """('<run_id>', '<suffix>') of a key 'jettison/<run_id>/<suffix>'."""
    parts = key.split("/", 2)
    if len(parts) != 3 or parts[0] != topics.ROOT:
        raise RunFileError(f"topic {key!r} is not a jettison key (jettison/<run_id>/...)")
    return parts[1], parts[2]


def check_readable(path: str | Path) -> Path:
    path = Path(path)
    if not path.is_file():
        raise RunFileError(f"no such MCAP file: {str(path)!r}")
    with open(path, "rb") as f:
        if f.read(8) != b"\x89MCAP0\r\n":
            raise RunFileError(f"{str(path)!r} is not an MCAP file (bad magic)")
    return path


def message_counts(path: str | Path) -> dict[str, int] | None:
    """Messages per topic from the file's summary statistics; None without a summary."""
    with open(path, "rb") as f:
        try:
            summary = make_reader(f).get_summary()
        except Exception:  # a truncated file: no footer, no summary
            return None
    if summary is None or summary.statistics is None:
        return None
    by_id = summary.statistics.channel_message_counts
    return {ch.topic: by_id.get(cid, 0) for cid, ch in summary.channels.items()}


def total_messages(path: str | Path, suffix_patterns: Sequence[str] = ("**",)) -> int | None:
    """Messages on the topics matching the patterns, from the summary (None without one)."""
    counts = message_counts(path)
    if counts is None:
        return None
    return sum(n for key, n in counts.items()
               if any(topics.matches(p, split_key(key)[1]) for p in suffix_patterns))


def iter_raw(path: str | Path, suffix_patterns: Sequence[str] | None = None,
             on_damage=warn_damage) -> Iterator[RawRecord]:
    """Records in log-time order, their payload bytes exactly as recorded. A file cut
    short is read up to its damaged tail (`on_damage(err)` is told)."""
    with open(path, "rb") as f:
        for topic, msg in iter_records(f, on_damage):
            _run_id, suffix = split_key(topic)
            if suffix_patterns is not None and not any(
                    topics.matches(p, suffix) for p in suffix_patterns):
                continue
            yield RawRecord(topic, suffix, msg.log_time, msg.publish_time, msg.data)


def iter_decoded(path: str | Path, suffix_patterns: Sequence[str] | None = None,
                 on_damage=warn_damage, skipped: dict[str, int] | None = None
                 ) -> Iterator[tuple[str, dict]]:
    """(suffix, decoded message) in log-time order, also from a file cut short. Records
    that cannot be used (mcap_reader.usable) are skipped and counted in `skipped`, or,
    without it, reported in a warning on stderr at the end."""
    counts: dict[str, int] = {} if skipped is None else skipped
    for rec in iter_raw(path, suffix_patterns, on_damage):
        message, _why = usable(rec.suffix, rec.data)
        if message is None:
            counts[rec.suffix] = counts.get(rec.suffix, 0) + 1
            continue
        yield rec.suffix, message
    if skipped is None:
        warn_skipped(path, counts)


def read_scenario(path: str | Path) -> dict:
    meta = read_metadata(path)
    if "scenario" not in meta:
        raise RunFileError(f"{str(path)!r} has no scenario metadata (not written by the recorder?)")
    return json.loads(meta["scenario"]["json"])
