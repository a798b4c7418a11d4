"""Diagnostic variants of the lockstep benchmark, started by hand instead of by the launcher.

Each variant runs the coordinator and one or two `TimedIdleParticipant`s as
`jettison service` processes, with or without the recorder (optionally at a lower
CPU priority), and measures the step interval from the wall clock at each step's
entry in the first participant, and the CPU time each process spent per step
(from its rusage at exit, start-up included but amortized over the steps). It
tells where a step's time goes: the second participant, the recorder, the
coordinator. Used by `lockstep.py --diagnose`.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from jettison.interface import transport

DT = 1.0 / 1024.0
NAMES = ("idle_a", "idle_b")
RECORDER_NICENESS = 10


@dataclass(frozen=True)
class Variant:
    participants: int  # 1 or 2, all in stage 0
    recorder: str  # "none" | "normal" | "nice"

    @property
    def label(self) -> str:
        return f"{self.participants} participant(s), recorder {self.recorder}"


VARIANTS = (Variant(1, "none"), Variant(2, "none"), Variant(2, "normal"), Variant(2, "nice"))


def scenario_toml(steps: int, names: tuple[str, ...], work: Path) -> str:
    lines = ["[run]", 'name = "lockstep-diag"', f"t_end = {steps * DT!r}",
             f"coupling_dt = {DT!r}", "join_timeout_s = 60.0", "step_timeout_s = 30.0", ""]
    for name in names:
        lines += [f"[participants.{name}]", 'entry = "_lockstep_participants:TimedIdleParticipant"',
                  f'options = {{ timing = "{work / (name + ".txt")}" }}', ""]
    return "\n".join(lines)


def service(name: str, common: list[str], extra: list[str], log: Path,
            nice: bool = False) -> subprocess.Popen:
    prefix = ["nice", "-n", str(RECORDER_NICENESS)] if nice else []
    return subprocess.Popen(prefix + [sys.executable, "-m", "jettison", "service", name, *common, *extra],
                            stdout=open(log, "wb"), stderr=subprocess.STDOUT)


def wait_cpu_s(proc: subprocess.Popen) -> float:
    """Wait for a child and return the CPU seconds (user + system) it used."""
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    return usage.ru_utime + usage.ru_stime


def run_variant(variant: Variant, steps: int) -> dict:
    with tempfile.TemporaryDirectory(prefix="jettison-lockstep-diag-") as tmp:
        work = Path(tmp)
        names = NAMES[:variant.participants]
        scenario = work / "scenario.toml"
        scenario.write_text(scenario_toml(steps, names, work))
        endpoint = f"tcp/127.0.0.1:{transport.free_tcp_port()}"
        common = ["--scenario", str(scenario), "--run-id", f"diag-{os.getpid()}"]
        procs: dict[str, subprocess.Popen] = {}
        observers: list[str] = []
        if variant.recorder != "none":
            procs["recorder"] = service("recorder", common, ["--connect", endpoint, "--out",
                                        str(work / "run.mcap")], work / "recorder.log",
                                        nice=variant.recorder == "nice")
            observers = ["--observer", "recorder"]
        for name in names:
            procs[name] = service(name, common, ["--connect", endpoint], work / f"{name}.log")
        procs["coordinator"] = service("coordinator", common, ["--listen", endpoint, *observers],
                                       work / "coordinator.log")
        cpu_s = {name: wait_cpu_s(p) for name, p in procs.items()}
        failed = {n: p.returncode for n, p in procs.items() if p.returncode != 0}
        if failed:
            raise RuntimeError(f"{variant.label}: exit codes {failed}")
        entries = [int(x) for x in (work / f"{names[0]}.txt").read_text().split()]
    intervals_us = [(b - a) / 1e3 for a, b in zip(entries, entries[1:], strict=False)]
    return {"median_step_interval_us": statistics.median(intervals_us),
            "mean_step_interval_us": statistics.fmean(intervals_us),
            "cpu_us_per_step": {n: 1e6 * s / steps for n, s in cpu_s.items()}}


def print_variants(steps: int) -> dict[str, dict]:
    out = {}
    for variant in VARIANTS:
        fig = run_variant(variant, steps)
        cpu = ", ".join(f"{n} {v:.0f}" for n, v in fig["cpu_us_per_step"].items())
        print(f"diagnose, {variant.label}, {steps} steps: step interval median "
              f"{fig['median_step_interval_us']:.1f} us, mean {fig['mean_step_interval_us']:.1f} us; "
              f"CPU us/step: {cpu}", flush=True)
        out[variant.label] = fig
    return out
