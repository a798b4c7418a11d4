"""Who may write which key: the rule every receiver applies to a message's sender.

The coordinator admits participants; each says in its ready message which keys it
writes (`Participant.writes`), and the coordinator's status carries that roster to
everyone. A message is then used only if its sender may write its key:

- participants/<name>/...   only <name> (each speaks for itself; no roster needed);
- coord/...                 only the coordinator;
- events/bus                any admitted participant (it reports messages it refused);
- any other key             an admitted participant whose `writes` match it. An observer
                            that joined late (a monitor, not named by the scenario) may
                            not write a key that a participant of the run writes.

This stops a careless or buggy peer (a second run on the same endpoint, a test script,
a solver publishing a key it did not declare): its messages are refused and reported.
It does not stop a malicious one, which can put any name in the `sender` field; for that,
Zenoh's TLS transport and access control (docs/interface.md, 5.6).
"""

from __future__ import annotations

from dataclasses import dataclass

from . import topics

COORDINATOR = "coordinator"
BUS_EVENTS = "events/bus"  # topics.events("bus"): the "rejected" events


class Pending:
    """The roster does not name the sender yet: ask again once the next status arrives."""

    def __repr__(self) -> str:
        return "PENDING"


PENDING = Pending()


@dataclass(frozen=True)
class Writer:
    name: str
    writes: tuple[str, ...]
    late: bool = False  # an observer the scenario does not name, that joined of its own accord


class WriteRights:
    """The roster's writes, as the coordinator's status gives them (`roster` entries with
    name, writes and late); None until a status has arrived."""

    def __init__(self, roster: list[dict] | None = None):
        self.writers: dict[str, Writer] | None = None
        if roster is not None:
            self.update(roster)

    def update(self, roster: list[dict]) -> None:
        self.writers = {e["name"]: Writer(e["name"], tuple(e.get("writes", ())), bool(e.get("late")))
                        for e in roster}

    def refusal(self, sender: str, suffix: str) -> str | None | Pending:
        """None when `sender` may write `suffix`; else why not, or PENDING when the roster
        does not name the sender (yet)."""
        parts = suffix.split("/")
        if parts[0] == "participants":
            speaks_for = parts[1] if len(parts) == 3 else None
            return None if speaks_for == sender else f"{sender!r} may not write {suffix} " \
                                                      f"(only {speaks_for!r} may)"
        if parts[0] == "coord":
            return None if sender == COORDINATOR else f"only the coordinator writes {suffix}"
        if sender == COORDINATOR and suffix == BUS_EVENTS:
            return None
        if self.writers is None or sender not in self.writers:
            return PENDING
        if suffix == BUS_EVENTS:
            return None
        return self._declared(self.writers[sender], suffix)

    def _declared(self, writer: Writer, suffix: str) -> str | None:
        if not any(topics.matches(p, suffix) for p in writer.writes):
            return f"{writer.name!r} was admitted to write {list(writer.writes)}, not {suffix}"
        if writer.late:
            owners = [w.name for w in self.writers.values()
                      if not w.late and any(topics.matches(p, suffix) for p in w.writes)]
            if owners:
                return f"{suffix} is written by {owners}; an observer that joined late may not write it"
        return None

    def unknown(self, sender: str) -> str:
        """Why a sender that never appeared in the roster is refused."""
        return f"{sender!r} was never admitted to the run"
