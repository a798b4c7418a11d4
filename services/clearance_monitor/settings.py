"""The [safety] table: what counts as too close (light: read by the monitors and the report)."""

from __future__ import annotations

from dataclasses import dataclass

from jettison.settings import section_keys, setting
from jettison.settings.keys import non_negative


@dataclass(frozen=True)
class SafetySettings:
    min_clearance: float = setting(0.0, non_negative, unit="m",
                                   doc="a clearance below this is unsafe: monitors warn")


KEYS = section_keys(SafetySettings)
