"""Building and checking messages against their schemas."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from . import schemas
from .codec import pack, unpack

_SHAPES = {"vec3": (3,), "quat_wxyz": (4,)}


class MessageError(ValueError):
    """A message that does not match its schema."""


def make(schema_name: str, **fields: Any) -> dict:
    """A message body (without header) of a schema, its fields checked and typed."""
    schema = schemas.get(schema_name)
    missing = [f for f in schema.fields if f not in fields and f not in schema.optional]
    extra = [f for f in fields if f not in schema.fields]
    if missing or extra:
        raise MessageError(f"{schema_name}: missing fields {missing}, unknown fields {extra}")
    out: dict[str, Any] = {"schema": schema.name, "version": schema.version}
    for name, value in fields.items():
        out[name] = _typed(schema_name, name, schema.fields[name][0], value)
    return out


def _typed(schema_name: str, name: str, kind: str, value: Any) -> Any:
    if kind in _SHAPES:
        arr = np.asarray(value, dtype=np.float64)
        if arr.shape != _SHAPES[kind]:
            raise MessageError(f"{schema_name}.{name}: shape {arr.shape}, expected {_SHAPES[kind]}")
        return arr
    if kind == "f64":
        return float(value)
    if kind == "i64":
        return int(value)
    if kind == "array":
        return np.asarray(value)
    return value


def stamp(body: dict, run_id: str, sender: str, step: int, t: float) -> dict:
    """Add the header fields to a message body; returns a new dict."""
    return {**body, "run_id": run_id, "sender": sender, "step": int(step), "t": float(t),
            "sent_ns": time.time_ns()}


def encode(message: dict) -> bytes:
    return pack(message)


def decode(payload: bytes) -> dict:
    return unpack(payload)
