"""Errors the CFD solver raises on bad input (a ValueError subclass, naming the key)."""


class CfdInputError(ValueError):
    """A scenario key or mesh the solver cannot use; the message names the key and value."""
