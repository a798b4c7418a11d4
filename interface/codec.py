"""msgpack encoding of messages, with numpy arrays that round-trip exactly.

An array travels as the map {"dtype": "<f8", "shape": [3], "data": <bytes>}: the
dtype as numpy's little-endian type string, C order. Decoding turns any map with
exactly those three keys back into an array of that dtype and shape.
"""

from __future__ import annotations

from typing import Any

import msgpack
import numpy as np

ARRAY_KEYS = frozenset(("dtype", "shape", "data"))


def _encode_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        arr = obj if obj.flags.c_contiguous else obj.copy(order="C")  # keeps 0-d arrays 0-d
        little = arr.astype(arr.dtype.newbyteorder("<"), copy=False)
        return {"dtype": little.dtype.str, "shape": list(arr.shape), "data": little.tobytes()}
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"cannot encode {type(obj).__name__} in a jettison message")


def _decode_hook(obj: dict) -> Any:
    if len(obj) == 3 and ARRAY_KEYS.issuperset(obj):
        return np.frombuffer(obj["data"], dtype=np.dtype(obj["dtype"])).reshape(tuple(obj["shape"])).copy()
    return obj


def pack(message: dict) -> bytes:
    return msgpack.packb(message, default=_encode_default, use_bin_type=True)


def unpack(payload: bytes) -> dict:
    return msgpack.unpackb(payload, object_hook=_decode_hook, raw=False, strict_map_key=False)
