"""Protobuf classes built from the foxglove-sdk's own schema definitions, to decode what
jettison writes for Foxglove (the export's file, the live view's WebSocket messages)
independently of how it was written."""

from __future__ import annotations

import functools

from foxglove import messages as fm


@functools.cache
def sdk_class(name: str):
    """(protobuf message class, the SDK's schema) of `foxglove.<name>`, from the SDK's
    FileDescriptorSet (`foxglove.messages.<Type>.get_schema()`)."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    schema = getattr(fm, name.split(".", 1)[1]).get_schema()
    assert schema.encoding == "protobuf"
    pool = descriptor_pool.DescriptorPool()
    for file in descriptor_pb2.FileDescriptorSet.FromString(schema.data).file:
        pool.Add(file)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(name)), schema
