"""The coordinator's overhead per coupling step, against a raw Zenoh round trip.

Two idle participants (their step returns {}) run through the real launcher, with
the recorder and the coordinator as their own processes, over >= 10 000 steps:
once in the same stage (the headline figure) and once in two stages. Every
microsecond of such a step is the bus's. From the recorded MCAP:

    overhead per step = (last StepDone's sent_ns - first StepCommand's sent_ns) / steps

so process start-up, the join handshake and teardown are excluded. The median of
the intervals between consecutive steps' first commands is printed beside it.

In the same run, the floor it is compared with: a raw Zenoh request/response round
trip between two processes on loopback (ping on pub/sub, the other process
publishes pong), with the bus's own session and publisher settings (peer mode,
reliable, BLOCK) and its callback -> queue -> thread hand-off, after a warm-up.
A same-stage step needs at least one such round trip (command out, done back), a
two-stage step two, so the ideal ratio overhead / raw RTT is 1 (2 for two stages).

    /work/venv/bin/python benchmarks/lockstep.py [--steps 10000] [--pings 5000]
        [--profile DIR]   # an extra run with the participants under cProfile
        [--diagnose]      # hand-started variants: 1 or 2 participants, recorder or not

Last line of output: one JSON object with the figures, units in the key names.
"""

from __future__ import annotations

import argparse
import json
import os
import pstats
import queue
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BENCH_DIR = Path(__file__).resolve().parent
# The subprocesses import the participants from here (entry = "module:Class").
os.environ["PYTHONPATH"] = os.pathsep.join(
    p for p in (str(BENCH_DIR), os.environ.get("PYTHONPATH", "")) if p)
sys.path.insert(0, str(BENCH_DIR))

from _lockstep_participants import STOP, ping_key, pong_key  # noqa: E402

from jettison.interface import messages, topics, transport  # noqa: E402
from jettison.interface.mcap_reader import read_messages, read_metadata  # noqa: E402
from jettison.launcher import Launcher  # noqa: E402

DT = 1.0 / 1024.0  # exact in binary: t_end = steps * DT gives exactly `steps` steps
MODULE = "_lockstep_participants"
ECHO_READY_TIMEOUT_S = 30.0
FIRST_PONG_TIMEOUT_S = 30.0
PONG_TIMEOUT_S = 5.0


# -- The lockstep through the real launcher.
def scenario_toml(steps: int, stages: tuple[int, int], cls: str, profile_dir: Path | None) -> str:
    lines = [
        "[run]", 'name = "lockstep-bench"', f"t_end = {steps * DT!r}", f"coupling_dt = {DT!r}",
        "join_timeout_s = 60.0", "step_timeout_s = 30.0", "",
    ]
    for name, stage in zip(("idle_a", "idle_b"), stages, strict=True):
        lines += [f"[participants.{name}]", f'entry = "{MODULE}:{cls}"', f"stage = {stage}"]
        if profile_dir is not None:
            lines.append(f'options = {{ profile = "{profile_dir / (name + ".prof")}" }}')
        lines.append("")
    return "\n".join(lines)


def run_lockstep(steps: int, stages: tuple[int, int], work: Path,
                 cls: str = "IdleParticipant", profile_dir: Path | None = None) -> dict:
    """Run the idle pair through the launcher; the per-step figures from its MCAP."""
    label = f"stages{stages[0]}{stages[1]}" + ("-profiled" if profile_dir else "")
    path = work / f"{label}.toml"
    path.write_text(scenario_toml(steps, stages, cls, profile_dir))
    result = Launcher(path, work / label, show_progress=False).run()
    if result.status != "completed":
        raise RuntimeError(f"benchmark run {label} failed: {result.error} (logs in {result.run_dir})")
    mcap = result.run_dir / "run.mcap"
    figures = per_step_figures(mcap, steps, n_stages=len(set(stages)))
    figures["recorder_missing"] = json.loads(read_metadata(mcap)["completeness"]["missing"])
    figures["wall_s"] = result.summary["wall_time_s"]
    return figures


def per_step_figures(mcap: Path, steps: int, n_stages: int) -> dict:
    first_command_ns: dict[int, int] = {}
    commands = 0
    last_done_ns = 0
    done_steps: dict[str, int] = {}
    for rec in read_messages(mcap, topics_=[topics.STEP, "participants/*/done"]):
        m = rec.message
        if m["step"] < 0:
            continue  # the initial stage (step -1) is not a coupling step
        if rec.suffix == topics.STEP:
            commands += 1
            first_command_ns[m["step"]] = min(first_command_ns.get(m["step"], m["sent_ns"]),
                                              m["sent_ns"])
        else:
            done_steps[m["sender"]] = done_steps.get(m["sender"], 0) + 1
            if m["step"] == steps - 1:
                last_done_ns = max(last_done_ns, m["sent_ns"])
    if commands != steps * n_stages or any(n != steps for n in done_steps.values()):
        raise RuntimeError(f"{mcap}: {commands} step commands, done counts {done_steps}; "
                           f"expected {steps * n_stages} and {steps} each")
    starts = [first_command_ns[n] for n in range(steps)]
    intervals_us = [(b - a) / 1e3 for a, b in zip(starts, starts[1:], strict=False)]
    return {"overhead_us_per_step": (last_done_ns - starts[0]) / 1e3 / steps,
            "median_step_interval_us": statistics.median(intervals_us),
            "p99_step_interval_us": sorted(intervals_us)[int(0.99 * len(intervals_us))]}


# -- The raw Zenoh round trip it is compared with.
def typical_payload() -> bytes:
    """A payload the size of a real step command, so that both carry the same bytes."""
    body = messages.make("jettison.StepCommand", dt=DT, stage=0, expect={})
    return messages.encode(messages.stamp(body, "lockstep-bench-0-0", "coordinator", 1234, 1.0))


def start_echo(endpoint: str, run_id: str) -> subprocess.Popen:
    echo = subprocess.Popen([sys.executable, str(BENCH_DIR / f"{MODULE}.py"), "echo", endpoint, run_id],
                            stdout=subprocess.PIPE, text=True)
    deadline = time.monotonic() + ECHO_READY_TIMEOUT_S
    while echo.stdout.readline().strip() != "echo ready":
        if echo.poll() is not None or time.monotonic() > deadline:
            echo.kill()
            raise RuntimeError("the echo process did not start")
    return echo


def raw_round_trips(pings: int, warmup: int) -> list[float]:
    """Round-trip times in µs of `pings` ping -> pong exchanges, after `warmup` more."""
    endpoint = f"tcp/127.0.0.1:{transport.free_tcp_port()}"
    run_id = f"rtt-{os.getpid()}"
    echo = start_echo(endpoint, run_id)
    inbox: queue.SimpleQueue[bytes] = queue.SimpleQueue()
    body = typical_payload()
    try:
        with transport.open_session(listen=["tcp/127.0.0.1:0"], connect=[endpoint]) as session:
            ping = transport.declare_publisher(session, ping_key(run_id))
            sub = session.declare_subscriber(pong_key(run_id),
                                             lambda sample: inbox.put(sample.payload.to_bytes()))
            await_route(ping, inbox, body)
            rtts = [exchange(ping, inbox, seq, body) for seq in range(warmup + pings)]
            ping.put(STOP)
            sub.undeclare()
        echo.wait(timeout=10.0)
    finally:
        if echo.poll() is None:
            echo.kill()
    return rtts[warmup:]


def await_route(ping, inbox: queue.SimpleQueue, body: bytes) -> None:
    """Until both subscriptions are known, pings are dropped: repeat until one returns."""
    deadline = time.monotonic() + FIRST_PONG_TIMEOUT_S
    while time.monotonic() < deadline:
        ping.put(b"hello" + body)
        try:
            inbox.get(timeout=0.1)
        except queue.Empty:
            continue
        time.sleep(0.2)  # the other repeated hellos come back too: let them, then drop them
        while not inbox.empty():
            inbox.get_nowait()
        return
    raise RuntimeError("the echo never answered")


def exchange(ping, inbox: queue.SimpleQueue, seq: int, body: bytes) -> float:
    tag = seq.to_bytes(8, "little")
    started = time.perf_counter_ns()
    ping.put(tag + body)
    reply = inbox.get(timeout=PONG_TIMEOUT_S)
    elapsed_us = (time.perf_counter_ns() - started) / 1e3
    if reply[:8] != tag:
        raise RuntimeError(f"pong {reply[:8]!r} out of order, expected {tag!r}")
    return elapsed_us


# -- Profiling (an extra run: cProfile slows the participants down).
def print_profile(profile_dir: Path, limit: int = 25) -> None:
    for prof in sorted(profile_dir.glob("*.prof")):
        print(f"\n--- cProfile of {prof.stem} (tottime, top {limit})")
        pstats.Stats(str(prof)).sort_stats("tottime").print_stats(limit)


def load_average() -> float:
    """1-minute load average: a machine shared with other jobs inflates every figure."""
    return os.getloadavg()[0]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--pings", type=int, default=5_000)
    parser.add_argument("--warmup", type=int, default=500)
    parser.add_argument("--profile", type=Path, help="also run the participants under cProfile")
    parser.add_argument("--diagnose", action="store_true",
                        help="also run hand-started variants: 1 or 2 participants, with and "
                             "without the recorder, the recorder niced")
    args = parser.parse_args(argv)
    load_before = load_average()

    # The raw round trip before and after the lockstep runs: the load may drift between.
    rtts = raw_round_trips(args.pings // 2, args.warmup)
    with tempfile.TemporaryDirectory(prefix="jettison-lockstep-") as tmp:
        work = Path(tmp)
        same = run_lockstep(args.steps, (0, 0), work)
        two = run_lockstep(args.steps, (0, 1), work)
        rtts += raw_round_trips(args.pings - args.pings // 2, args.warmup)
        if args.profile:
            args.profile.mkdir(parents=True, exist_ok=True)
            run_lockstep(args.steps, (0, 0), work, "ProfiledIdleParticipant", args.profile.resolve())
            print_profile(args.profile)
    if args.diagnose:
        from _lockstep_variants import print_variants
        print_variants(args.steps)
    load_after = load_average()

    rtt_median, rtt_mean = statistics.median(rtts), statistics.fmean(rtts)
    print(f"raw Zenoh round trip ({len(rtts)} in two halves, each after {args.warmup} warm-up, "
          f"{len(typical_payload())} B): median {rtt_median:.1f} us, mean {rtt_mean:.1f} us, "
          f"p99 {sorted(rtts)[int(0.99 * len(rtts))]:.1f} us")
    for label, fig in (("same stage", same), ("two stages", two)):
        print(f"lockstep, 2 idle participants, {label}, {args.steps} steps: "
              f"{fig['overhead_us_per_step']:.1f} us/step mean "
              f"(median step interval {fig['median_step_interval_us']:.1f} us, "
              f"p99 {fig['p99_step_interval_us']:.1f} us); run wall {fig['wall_s']:.1f} s; "
              f"recorder missing {fig['recorder_missing'] or 'nothing'}")
    ratio = same["overhead_us_per_step"] / rtt_median
    print(f"ratio same-stage overhead / raw median RTT: {ratio:.2f} "
          f"(two stages: {two['overhead_us_per_step'] / rtt_median:.2f}; ideal 1 and 2)")
    print(f"load average (1 min) {load_before:.2f} before, {load_after:.2f} after, "
          f"on {os.cpu_count()} CPUs")
    print(json.dumps({
        "overhead_us_per_step": round(same["overhead_us_per_step"], 2),
        "raw_rtt_us": round(rtt_median, 2),
        "ratio": round(ratio, 3),
        "two_stage_overhead_us_per_step": round(two["overhead_us_per_step"], 2),
        "raw_rtt_mean_us": round(rtt_mean, 2),
        "median_step_interval_us": round(same["median_step_interval_us"], 2),
        "two_stage_median_step_interval_us": round(two["median_step_interval_us"], 2),
        "steps": args.steps,
        "load_avg_1min_before": round(load_before, 2),
        "load_avg_1min_after": round(load_after, 2),
    }))


if __name__ == "__main__":
    main()
