"""The [dynamics] table: the keys the dynamics reads, declared once (light: no DART)."""

from __future__ import annotations

from dataclasses import dataclass

from jettison.settings import from_table, section_keys, setting
from jettison.settings.keys import positive


@dataclass(frozen=True)
class DynamicsSettings:
    internal_dt: float = setting(1.0e-4, positive, unit="s", doc="DART's step inside a coupling step")
    event_tolerance: float = setting(1.0e-6, positive, unit="s", doc="event location accuracy")

    @classmethod
    def from_scenario(cls, scenario: dict) -> DynamicsSettings:
        """From the [dynamics] table of a loaded scenario (validated, defaults filled in)."""
        return from_table(cls, scenario["dynamics"])


KEYS = section_keys(DynamicsSettings)
