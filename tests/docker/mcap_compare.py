"""Two run recordings compared message by message, header fields aside.

The header (run_id, sender, sent_ns) says who sent a message and when on the wall
clock: it differs between two runs of one scenario by design. Everything else a
participant published is the computation's result: equal, its numbers to round-off
(FLOAT_REL_TOL below).
"""

from __future__ import annotations

from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from jettison.interface.mcap_reader import read_messages

HEADER_FIELDS = ("run_id", "sender", "sent_ns")
# numpy's OpenBLAS picks its kernels by the CPU it detects, and a container can be told
# another CPU than its host (SkylakeX against Haswell on the CI machine): the small
# matrix products of the dynamics then round differently. Measured between the two on
# the no-air standard case: positions 2e-16, velocities 2e-14, the finite-difference
# accelerations and reactions 1e-10 of each field's size; a defect differs by O(1).
# Numbers are compared to FLOAT_REL_TOL of the field's largest entry, the rest exactly.
FLOAT_REL_TOL = 1e-8
# The topics whose values are the physics: the same scenario must give the same values.
PHYSICS_TOPICS = ("state/*", "springs/*", "joints/*", "events/*")


def topic_counts(path: Path) -> Counter:
    return Counter(rec.suffix for rec in read_messages(path))


def plain(value):
    """Arrays as nested lists, so that `==` compares every element exactly."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return value


def values_by_topic(path: Path, patterns=PHYSICS_TOPICS) -> dict[str, list[dict]]:
    """Per topic, the messages without their header fields, ordered by (step, t)."""
    out: dict[str, list[dict]] = defaultdict(list)
    for rec in read_messages(path, list(patterns)):
        out[rec.suffix].append({k: plain(v) for k, v in rec.message.items()
                                if k not in HEADER_FIELDS})
    for messages in out.values():
        messages.sort(key=lambda m: (m.get("step", 0), m.get("t", 0.0)))
    return dict(out)


def first_difference(a: dict[str, list[dict]], b: dict[str, list[dict]]) -> str:
    """'' when equal, else where the first difference lies (for the assertion message)."""
    if sorted(a) != sorted(b):
        return f"topics differ: {sorted(set(a) ^ set(b))}"
    for topic in sorted(a):
        if len(a[topic]) != len(b[topic]):
            return f"{topic}: {len(a[topic])} vs {len(b[topic])} messages"
        for n, (ma, mb) in enumerate(zip(a[topic], b[topic], strict=True)):
            keys = sorted(k for k in set(ma) | set(mb) if not _same(ma.get(k), mb.get(k)))
            if keys:
                return f"{topic} message {n}: fields {keys} differ: " + ", ".join(
                    f"{k}={ma.get(k)!r} vs {mb.get(k)!r}" for k in keys[:3])
    return ""


def _floats(value) -> np.ndarray | None:
    """The value as a float array if it is a float or a (nested) list of floats."""
    if isinstance(value, float) or (isinstance(value, list) and value
                                     and all(isinstance(v, float | list) for v in value)):
        try:
            return np.asarray(value, float)
        except ValueError:
            return None
    return None


def _same(x, y) -> bool:
    """Equal, numbers to FLOAT_REL_TOL of the field's largest entry (see above)."""
    if x == y:
        return True
    fx, fy = _floats(x), _floats(y)
    if fx is None or fy is None or fx.shape != fy.shape:
        return False
    scale = max(float(np.max(np.abs(fx))), float(np.max(np.abs(fy))), 1e-300)
    return float(np.max(np.abs(fx - fy))) <= FLOAT_REL_TOL * scale
