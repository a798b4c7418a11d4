"""Minimal JSON Schemas of the Foxglove message types the export writes.

They follow the field names and types of the published foxglove schemas
(github.com/foxglove/foxglove-sdk, schemas/jsonschema), with every nested type
inlined as Foxglove's own files do, and list as `required` the fields that the
export always writes. Only what the export uses is described: FrameTransform,
SceneUpdate (entities with triangle lists and arrows) and Log.
"""

from __future__ import annotations

import json


def _obj(title: str, properties: dict, required: list[str] | None = None) -> dict:
    return {"title": title, "type": "object", "properties": properties,
            "required": list(properties) if required is None else required}


def _numbers(title: str, names: str) -> dict:
    return _obj(title, {n: {"type": "number"} for n in names})


def time_() -> dict:
    return _obj("time", {"sec": {"type": "integer", "minimum": 0},
                         "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}})


def duration() -> dict:
    return _obj("duration", {"sec": {"type": "integer"},
                             "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}})


def vector3() -> dict:
    return _numbers("foxglove.Vector3", "xyz")


def quaternion() -> dict:
    return _numbers("foxglove.Quaternion", "xyzw")


def pose() -> dict:
    return _obj("foxglove.Pose", {"position": vector3(), "orientation": quaternion()})


def color() -> dict:
    return _numbers("foxglove.Color", "rgba")


def _array(items: dict) -> dict:
    return {"type": "array", "items": items}


def triangle_list() -> dict:
    return _obj("foxglove.TriangleListPrimitive", {
        "pose": pose(), "points": _array(_numbers("foxglove.Point3", "xyz")), "color": color(),
        "colors": _array(color()), "indices": _array({"type": "integer", "minimum": 0})})


def arrow() -> dict:
    return _obj("foxglove.ArrowPrimitive", {
        "pose": pose(), "shaft_length": {"type": "number"}, "shaft_diameter": {"type": "number"},
        "head_length": {"type": "number"}, "head_diameter": {"type": "number"}, "color": color()})


def scene_entity() -> dict:
    key_value = _obj("foxglove.KeyValuePair", {"key": {"type": "string"},
                                               "value": {"type": "string"}})
    return _obj("foxglove.SceneEntity", {
        "timestamp": time_(), "frame_id": {"type": "string"}, "id": {"type": "string"},
        "lifetime": duration(), "frame_locked": {"type": "boolean"},
        "metadata": _array(key_value), "arrows": _array(arrow()),
        "triangles": _array(triangle_list()),
        # Written empty: described only as lists of objects.
        **{kind: _array({"type": "object"}) for kind in
           ("cubes", "spheres", "cylinders", "lines", "texts", "models")}},
        required=["timestamp", "frame_id", "id", "lifetime", "frame_locked"])


def scene_update() -> dict:
    deletion = _obj("foxglove.SceneEntityDeletion", {
        "timestamp": time_(), "type": {"type": "integer", "enum": [0, 1]},
        "id": {"type": "string"}})
    return _obj("foxglove.SceneUpdate", {"deletions": _array(deletion),
                                         "entities": _array(scene_entity())})


def frame_transform() -> dict:
    return _obj("foxglove.FrameTransform", {
        "timestamp": time_(), "parent_frame_id": {"type": "string"},
        "child_frame_id": {"type": "string"}, "translation": vector3(), "rotation": quaternion()})


def log() -> dict:
    return _obj("foxglove.Log", {
        "timestamp": time_(), "level": {"type": "integer", "enum": [0, 1, 2, 3, 4, 5]},
        "message": {"type": "string"}, "name": {"type": "string"}, "file": {"type": "string"},
        "line": {"type": "integer", "minimum": 0}})


SCHEMAS = {"foxglove.FrameTransform": frame_transform, "foxglove.SceneUpdate": scene_update,
           "foxglove.Log": log}


def schema_bytes(name: str) -> bytes:
    body = {"$schema": "https://json-schema.org/draft/2020-12/schema", **SCHEMAS[name]()}
    return json.dumps(body).encode()
