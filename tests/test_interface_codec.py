"""The message contract: arrays round-trip exactly, schemas are well-formed."""

from __future__ import annotations

import json

import numpy as np
import pytest

from jettison.interface import codec, messages, schemas, topics


@pytest.mark.parametrize("dtype", ["<f8", ">f8", "<f4", "<i8", "<i4", "|u1", "?", "<c16"])
@pytest.mark.parametrize("shape", [(), (3,), (2, 3), (4, 1, 2), (0, 3)])
def test_arrays_round_trip_exactly(dtype, shape):
    rng = np.random.default_rng(1)
    arr = np.asarray(rng.standard_normal(shape) * 1e6).astype(dtype)
    back = codec.unpack(codec.pack({"a": arr}))["a"]
    assert back.dtype == arr.dtype.newbyteorder("<") or back.dtype == arr.dtype
    assert back.shape == arr.shape
    np.testing.assert_array_equal(back, arr)


def test_float_bits_survive():
    """NaN payloads, signed zeros, subnormals and extremes come back bit for bit."""
    special = np.array([np.nan, -0.0, 5e-324, np.finfo(float).max, -np.inf, 1 / 3])
    back = codec.unpack(codec.pack({"x": special}))["x"]
    assert back.tobytes() == special.tobytes()


def test_message_fields_are_checked():
    with pytest.raises(messages.MessageError, match="missing"):
        messages.make("jettison.BodyLoads", body="b", force_world=[0, 0, 0])
    with pytest.raises(messages.MessageError, match="shape"):
        messages.make("jettison.BodyLoads", body="b", force_world=[0, 0], moment_world=[0, 0, 0])


def test_every_schema_renders_as_json_schema():
    for name in schemas.SCHEMAS:
        doc = json.loads(json.dumps(schemas.json_schema(name)))
        assert doc["title"] == name
        assert set(schemas.HEADER) <= set(doc["required"])
        for prop in doc["properties"].values():
            assert "$ref" not in prop or prop["$ref"] == "#/$defs/ndarray"


def test_stamped_message_round_trips():
    body = messages.make("jettison.BodyLoads", body="core", force_world=[1.0, 2.0, 3.0],
                         moment_world=[0.0, 0.0, -1.5])
    msg = messages.decode(messages.encode(messages.stamp(body, "r1", "cfd", 7, 0.008)))
    assert msg["step"] == 7 and msg["t"] == 0.008 and msg["sender"] == "cfd"
    np.testing.assert_array_equal(msg["force_world"], [1.0, 2.0, 3.0])


@pytest.mark.parametrize("pattern,key,expected", [
    ("state/*", "state/core", True), ("state/*", "state/a/b", False),
    ("**", "participants/x/done", True), ("participants/*/done", "participants/x/done", True),
    ("loads/core", "loads/core", True), ("loads/core", "loads/booster", False),
    ("field/**", "field/cfd/slice", True),
])
def test_topic_patterns(pattern, key, expected):
    assert topics.matches(pattern, key) is expected


def test_run_ids_must_be_single_chunks():
    with pytest.raises(ValueError):
        topics.prefix("a/b")
