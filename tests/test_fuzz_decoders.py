"""Fuzzing the message decoders and the scenario loader (Hypothesis, bounded, seeded).

What must hold for any input: random bytes and random msgpack never raise anything but
MessageError (with a reason) from the decoder, and never anything from the reader's
`usable`; a valid message with one field replaced is accepted only if it still fits its
schema; a scenario with one key set to a random value (non-finite, out of range, wrong
type) either loads or is refused with a ScenarioError that names the file and the key."""

from __future__ import annotations

import json
import math
import tomllib

import msgpack
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jettison.interface import messages, schemas, topics
from jettison.interface.mcap_reader import usable
from jettison.scenario import ScenarioError, builtin_scenario_path, load_scenario

FUZZ = settings(max_examples=150, deadline=None, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture])
KEYS = ["state/core", "loads/booster_right", "coord/step", "coord/status", "participants/cfd/ready",
        "participants/cfd/done", "events/bus", "field/cfd/surface", "anything/else"]

scalars = (st.none() | st.booleans() | st.integers(-2**63, 2**64 - 1) | st.floats() | st.text(max_size=8)
           | st.binary(max_size=16))
packable = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4)
                        | st.dictionaries(st.text(max_size=8), inner, max_size=5), max_leaves=12)
array_maps = st.fixed_dictionaries({"dtype": st.sampled_from(["<f8", "<i4", "|u1", "<c16", "bogus", 3]),
                                    "shape": st.lists(st.integers(-2, 5), max_size=3) | scalars,
                                    "data": st.binary(max_size=40) | scalars})


def _refused_cleanly(payload: bytes, suffix: str) -> None:
    try:
        message = messages.decode_checked(payload, topics.schema_of(suffix))
    except messages.MessageError as err:
        assert str(err)
    else:
        assert messages.check(message, topics.schema_of(suffix)) is None
    message, why = usable(suffix, payload)
    assert (message is None) == bool(why)


@FUZZ
@given(st.binary(max_size=200), st.sampled_from(KEYS))
def test_random_bytes(payload, suffix):
    _refused_cleanly(payload, suffix)


@FUZZ
@given(packable | st.dictionaries(st.text(max_size=8), packable | array_maps, max_size=6),
       st.sampled_from(KEYS))
def test_random_msgpack(value, suffix):
    _refused_cleanly(msgpack.packb(value, use_bin_type=True), suffix)


def _valid_state() -> dict:
    body = messages.make("jettison.BodyState", body="core", position_world=[1, 2, 3],
                         orientation_wxyz=[1, 0, 0, 0], velocity_world=[0, 0, 0],
                         angular_velocity_world=[0, 0, 0], angular_velocity_body=[0, 0, 0],
                         acceleration_world=[0, 0, 0], angular_acceleration_world=[0, 0, 0])
    return messages.stamp(body, "r", "dynamics", 0, 0.0)


FIELDS = sorted(_valid_state())


@FUZZ
@given(st.sampled_from(FIELDS), packable | array_maps
       | st.lists(st.floats(), min_size=3, max_size=3).map(lambda v: np.array(v)))
def test_one_field_replaced(field, value):
    message = _valid_state()
    message[field] = value
    try:
        payload = messages.encode(message)
    except (TypeError, ValueError, OverflowError):
        return  # not encodable: it cannot be sent either
    _refused_cleanly(payload, "state/core")


# -- The scenario loader.
def _numeric_paths(value, path: str = "") -> list[str]:
    """Dotted paths of the standard case's numbers and number lists (not inside arrays of
    tables nor participants' free options)."""
    if isinstance(value, dict):
        return [p for k, v in value.items() if k not in ("options", "meta")
                for p in _numeric_paths(v, f"{path}.{k}" if path else k)]
    numeric = isinstance(value, int | float) and not isinstance(value, bool)
    numbers = isinstance(value, list) and value and all(isinstance(x, int | float | list) for x in value)
    return [path] if numeric or numbers else []


STANDARD = builtin_scenario_path("standard")
PATHS = _numeric_paths(load_scenario(STANDARD))


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) \
            else repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    return "[" + ", ".join(_toml(v) for v in value) + "]"


TEXT = st.text(st.characters(exclude_categories=("Cc", "Cs")), max_size=6)  # what TOML strings hold
values = (st.floats() | st.integers(-2**63, 2**63 - 1) | st.booleans() | TEXT
          | st.lists(st.floats() | st.integers(-10, 10), max_size=5)
          | st.lists(st.lists(st.floats(), min_size=3, max_size=3), min_size=3, max_size=3))


@FUZZ
@given(st.sampled_from(PATHS), values)
def test_scenario_with_one_random_value(tmp_path_factory, path, value):
    table, _, key = path.rpartition(".")
    text = f'extends = "{STANDARD}"\n[{table}]\n{key} = {_toml(value)}\n'
    tomllib.loads(text)  # the fuzz writes valid TOML; the loader's checks are under test
    case = tmp_path_factory.mktemp("fuzz") / "case.toml"
    case.write_text(text)
    try:
        load_scenario(case)
    except ScenarioError as err:
        assert err.file == str(case) and (err.key == path or path in str(err)), (path, value, str(err))
    else:
        finite = all(math.isfinite(x) for x in np.ravel(np.asarray(value, dtype=float))) \
            if not isinstance(value, str | bool) else True
        assert finite, f"{path} = {value!r} was accepted"


def test_the_fuzz_covers_the_keys_that_matter():
    assert {"run.t_end", "run.coupling_dt", "bodies.core.mass", "bodies.core.inertia_body",
            "bodies.booster_right.velocity_world", "springs.S1.stroke", "cfd.cfl"} <= set(PATHS)
    assert len(schemas.SCHEMAS) >= 12
