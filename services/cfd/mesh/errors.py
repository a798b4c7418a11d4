"""The one error type the mesh generator raises for bad input."""

from __future__ import annotations


class MeshInputError(ValueError):
    """The scenario or the poses cannot be meshed; the message names the key and value."""
