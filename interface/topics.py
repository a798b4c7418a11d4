"""Topic key expressions: everything a run publishes lives under `jettison/<run_id>/`.

| key (after the prefix)          | writer           | schema                     |
|---------------------------------|------------------|----------------------------|
| coord/step                      | coordinator      | jettison.StepCommand       |
| coord/status                    | coordinator      | jettison.RunStatus         |
| coord/join   (queryable)        | coordinator      | reply: jettison.Welcome    |
| participants/<name>/ready       | each participant | jettison.ParticipantReady  |
| participants/<name>/done        | each participant | jettison.StepDone          |
| participants/<name>/leave       | each participant | jettison.ParticipantLeave  |
| participants/<name>/progress    | each participant | jettison.StepProgress      |
| state/<body>                    | dynamics         | jettison.BodyState         |
| loads/<body>                    | an aero provider | jettison.BodyLoads         |
| springs/<spring>                | dynamics         | jettison.SpringState       |
| joints/<joint>                  | dynamics         | jettison.JointState        |
| clearance/<bodyA>-<bodyB>       | dynamics         | jettison.Clearance         |
| events/<source>                 | any              | jettison.Event             |
| field/<source>/<name>           | any, low rate    | jettison.Field             |
| alive/<name>  (liveliness)      | each process     | (token, no payload)        |
"""

from __future__ import annotations

import functools

ROOT = "jettison"


def prefix(run_id: str) -> str:
    if not run_id or any(c in run_id for c in "/*$?# "):
        raise ValueError(f"run id {run_id!r} must be non-empty and free of / * $ ? # and spaces")
    return f"{ROOT}/{run_id}"


def key(run_id: str, *parts: str) -> str:
    return "/".join([prefix(run_id), *parts])


def all_keys(run_id: str) -> str:
    return f"{prefix(run_id)}/**"


def suffix(run_id: str, full_key: str) -> str:
    """The part of a key after the run's prefix: 'state/core' for 'jettison/r1/state/core'."""
    head = prefix(run_id) + "/"
    if not full_key.startswith(head):
        raise ValueError(f"{full_key!r} is not under {head!r}")
    return full_key[len(head):]


STEP = "coord/step"
STATUS = "coord/status"
JOIN = "coord/join"


def ready(name: str) -> str:
    return f"participants/{name}/ready"


def done(name: str) -> str:
    return f"participants/{name}/done"


def leave(name: str) -> str:
    return f"participants/{name}/leave"


def progress(name: str) -> str:
    """A long step's progress (progress.py): the coordinator's sign of life, the launcher's line."""
    return f"participants/{name}/progress"


def alive(name: str) -> str:
    return f"alive/{name}"


def state(body: str) -> str:
    return f"state/{body}"


def loads(body: str) -> str:
    return f"loads/{body}"


def spring(name: str) -> str:
    return f"springs/{name}"


def joint(name: str) -> str:
    return f"joints/{name}"


def clearance(pair: str) -> str:
    return f"clearance/{pair}"


def events(source: str) -> str:
    return f"events/{source}"


def field(source: str, name: str) -> str:
    return f"field/{source}/{name}"


# The schema each key carries (the table above); a key not listed may carry any known schema.
SCHEMA_OF = (
    (STEP, "jettison.StepCommand"), (STATUS, "jettison.RunStatus"),
    ("participants/*/ready", "jettison.ParticipantReady"), ("participants/*/done", "jettison.StepDone"),
    ("participants/*/leave", "jettison.ParticipantLeave"),
    ("participants/*/progress", "jettison.StepProgress"), ("state/*", "jettison.BodyState"),
    ("loads/*", "jettison.BodyLoads"), ("springs/*", "jettison.SpringState"),
    ("joints/*", "jettison.JointState"), ("clearance/*", "jettison.Clearance"),
    ("events/*", "jettison.Event"), ("field/*/*", "jettison.Field"),
)


@functools.lru_cache(maxsize=4096)  # every arriving message asks; a run has a few dozen keys
def schema_of(suffix_key: str) -> str | None:
    """The schema a key must carry, or None where the table above does not fix one."""
    return next((schema for pattern, schema in SCHEMA_OF if matches(pattern, suffix_key)), None)


def matches(pattern: str, suffix_key: str) -> bool:
    """Zenoh-style match of a suffix against a pattern with `*` (one chunk) and `**`."""
    return _match(pattern.split("/"), suffix_key.split("/"))


def _match(pat: list[str], parts: list[str]) -> bool:
    if not pat:
        return not parts
    if pat[0] == "**":
        return any(_match(pat[1:], parts[i:]) for i in range(len(parts) + 1))
    if not parts:
        return False
    return (pat[0] == "*" or pat[0] == parts[0]) and _match(pat[1:], parts[1:])
