"""`jettison export-foxglove RUN.mcap OUT.mcap`: a run as Foxglove plays it in 3D.

Built on Foxglove's own SDK (`foxglove-sdk`): its message classes (protobuf-encoded
with the schemas the SDK ships) and its MCAP writer, with log_time = the simulation
time in ns. The topics and what each holds are convert.py's (the one conversion,
shared with the live view `jettison run --live`); this module reads the recorded
file: a first pass for the scales over the whole run (the largest load and |Cp|),
then every message in order through the converter into the file. A body that
publishes no state (a fixed reference) gets one transform at the first step, from the
scenario's pose.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import foxglove

from ..progress import Progress
from ..runfile import (
    check_readable,
    iter_decoded,
    iter_raw,
    message_counts,
    read_scenario,
    split_key,
    total_messages,
)
from .convert import READ, Channels, Converter, ConvertOptions, Scales, rotation_from_x, time_ns

__all__ = ["ExportOptions", "FoxgloveWriter", "export", "rotation_from_x", "time_ns"]


@dataclass
class ExportOptions:
    scene_period_s: float = 0.1
    arrow_max_m: float = 5.0
    n_around: int = 32
    show_progress: bool = True


class FoxgloveWriter(Channels):
    """The output file: the SDK's MCAP writer on a context of its own."""

    def __init__(self, path: Path):
        super().__init__(foxglove.Context())
        self.writer = foxglove.open_mcap(path, allow_overwrite=True, context=self.context)

    def close(self) -> None:
        self.close_channels()
        self.writer.close()


def _scales(path: Path, arrow_max_m: float, free) -> Scales:
    """The loads' and fields' largest values over the run (one pass before the export)."""
    scales = Scales(arrow_max_m)
    for suffix, m in iter_decoded(path, ["loads/*", "field/**"], on_damage=lambda err: None):
        scales.see(suffix, m, free)
    return scales


def _silent_bodies(path: Path, scenario: dict) -> set[str]:
    counts = message_counts(path)
    keys = counts.keys() if counts is not None else {
        r.topic for r in iter_raw(path, ["state/*"], on_damage=lambda err: None)}
    publishing = {split_key(k)[1].split("/", 1)[1] for k in keys
                  if split_key(k)[1].startswith("state/")}
    return set(scenario["bodies"]) - publishing


def export(path: str | Path, out_path: str | Path, options: ExportOptions | None = None) -> dict:
    """Write the Foxglove file; returns the number of messages per output topic."""
    options = options or ExportOptions()
    path = check_readable(path)
    scenario = read_scenario(path)
    out = FoxgloveWriter(Path(out_path))
    converter = Converter(scenario, out, Scales(), _silent_bodies(path, scenario),
                          ConvertOptions(options.scene_period_s, options.n_around))
    converter.scales = _scales(path, options.arrow_max_m, converter.free)
    progress = Progress("export-foxglove", total_messages(path, READ), options.show_progress)
    try:
        for n, (suffix, message) in enumerate(iter_decoded(path, READ), start=1):
            converter.convert(suffix, message)
            progress.update(n)
    finally:
        out.close()
        progress.close()
    return dict(out.counts)
