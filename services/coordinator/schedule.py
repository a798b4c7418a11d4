"""The lockstep schedule: step times, stages, and which inputs each stage is due.

Pure logic, no transport, so that the coupling order can be tested on its own.

Coupling order (see docs/interface.md): step n advances every participant from
t_n to t_n + dt. Stages run in increasing order; a participant of stage s sees
the outputs of step n from every stage before s, and of step n - 1 from its own
stage and the later ones (for stage 0 of step 0: the initial values, if any).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class StepTimes:
    t_start: float
    t_end: float
    dt: float

    @property
    def count(self) -> int:
        # A last partial step reaches t_end exactly; 1e-9 absorbs round-off in the ratio.
        return max(1, math.ceil((self.t_end - self.t_start) / self.dt - 1e-9))

    def t(self, n: int) -> float:
        return self.t_start + n * self.dt

    def dt_of(self, n: int) -> float:
        return min(self.dt, self.t_end - self.t(n))


@dataclass
class Ledger:
    """What has been published: the last step of each key, and the counts."""

    last_step: dict[str, int] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)

    def record(self, published: dict[str, int], step: int) -> None:
        for key, count in published.items():
            self.last_step[key] = step
            self.counts[key] = self.counts.get(key, 0) + count

    def expect(self) -> dict[str, int]:
        """Inputs due now: each key at the last step it was published in."""
        return dict(self.last_step)


def step_seen(writer_stage: int, reader_stage: int, n: int) -> int:
    """The step whose outputs of a writer in `writer_stage` a reader in `reader_stage`
    sees at step n: n from an earlier stage, n - 1 from its own or a later one."""
    return n if writer_stage < reader_stage else n - 1


def stages_of(participants: dict[str, int]) -> list[tuple[int, list[str]]]:
    """[(stage, [names])] in stage order, from {name: stage}."""
    by_stage: dict[int, list[str]] = {}
    for name, stage in participants.items():
        by_stage.setdefault(stage, []).append(name)
    return sorted((s, sorted(names)) for s, names in by_stage.items())
