"""`jettison run`: every service of a scenario as its own process, on loopback.

The launcher validates the scenario before anything starts, starts the recorder,
the participants and the coordinator, shows progress from the coordinator's
status topic, and tears everything down if any process fails, so that no process
is left hanging. It then writes summary.json from the recorded MCAP.

SIGTERM and SIGINT (a CI cancel, systemd, `timeout`, Ctrl-C) stop the run cleanly: the
coordinator announces the final status "interrupted", every process is stopped within
3 s (teardown.py), the recorder finishes its file, and summary.json says "interrupted".

`Launcher.resuming(run_dir)` starts a run that died again from its last whole checkpoint
(`jettison run --resume RUN_DIR`; resume.py).
"""

from __future__ import annotations

import json
import os
import queue
import signal
import socket
import subprocess
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from jettison.interface import checkpoint, messages, topics, transport
from jettison.scenario import load_scenario

from . import resume as resume_mod
from . import summary as summary_mod
from . import teardown
from .service import runnable
from .step_progress import PATTERN as STEP_PROGRESS
from .step_progress import StepProgressBook, describe
from .tools.progress import Progress

AFTER_COORDINATOR_S = 15.0  # the others leave right after the final status
FAILURE_NOTICE_S = 4.0  # a participant's death reaches the coordinator within ~1 s
LIVE_HOST = "127.0.0.1"  # the live view listens on this machine only


@dataclass(frozen=True)
class LiveOptions:
    """`jettison run --live`: the live view's port, and whether the run waits for a viewer."""

    port: int = 8765
    wait: bool = False

    @property
    def url(self) -> str:
        return f"ws://{LIVE_HOST}:{self.port}"

    def env(self) -> dict[str, str]:
        """The live service's settings (services/live/participant.py reads them)."""
        return {"JETTISON_LIVE_HOST": LIVE_HOST, "JETTISON_LIVE_PORT": str(self.port),
                "JETTISON_LIVE_WAIT": "1" if self.wait else "0"}


def check_live(live: LiveOptions) -> None:
    """Before anything starts: the SDK is installed and the port can be listened on."""
    if not 1 <= live.port <= 65535:
        raise ValueError(f"--live-port {live.port}: must be a port number, 1 to 65535")
    try:
        import foxglove  # noqa: F401  (the optional extra `foxglove`)
    except ImportError:
        raise ValueError("jettison run --live needs the foxglove SDK: "
                         "pip install 'jettison[foxglove]'") from None
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((LIVE_HOST, live.port))
        except OSError as err:
            raise ValueError(f"--live-port {live.port}: {LIVE_HOST}:{live.port} cannot be listened on "
                             f"({err.strerror}); pick another port") from None


@dataclass
class Process:
    name: str
    popen: subprocess.Popen
    log_path: Path


@dataclass
class RunResult:
    run_dir: Path
    status: str
    error: str
    summary: dict = field(default_factory=dict)
    signal: int | None = None  # the signal that interrupted it

    @property
    def exit_code(self) -> int:
        if self.status == "interrupted" and self.signal:
            return 128 + self.signal  # the shell's convention: 130 for Ctrl-C, 143 for SIGTERM
        return 0 if self.status == "completed" else 1


class Interrupted(Exception):
    """SIGTERM or SIGINT reached the launcher while the run was going."""


@contextmanager
def signals_interrupt(launcher: Launcher):
    """While inside, SIGTERM and SIGINT raise Interrupted (once: a second signal while the
    run is being stopped is only noted, so that the stop completes). Only the main thread
    can take signals; elsewhere (a launcher in a test's thread) nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, _frame):
        first = launcher.stop_signal is None
        launcher.stop_signal = launcher.stop_signal or signum
        if first and launcher.interruptible:
            raise Interrupted(signal.Signals(signum).name)

    previous = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


def default_run_dir(name: str) -> Path:
    return Path("runs") / f"{name}-{datetime.now().strftime('%Y%m%d-%H%M%S')}"


def service_command(*args: str) -> list[str]:
    return [sys.executable, "-m", "jettison", "service", *args]


class Launcher:
    def __init__(self, scenario_path: str | Path, out: str | Path | None = None,
                 no_aero: bool = False, show_progress: bool = True, live: LiveOptions | None = None):
        self.scenario_path = Path(scenario_path).resolve()
        self.scenario = load_scenario(self.scenario_path)  # errors before any process starts
        self.live = live
        if live is not None:
            check_live(live)
        self.scenario = runnable(self.scenario, no_aero)
        self.no_aero = no_aero
        name = self.scenario["run"]["name"]
        self.run_dir = Path(out) if out else default_run_dir(name)
        self.run_id = f"{name}-{os.getpid()}-{int(time.time())}".replace(".", "_")
        self.show_progress = show_progress
        self.processes: list[Process] = []
        self.status_queue: queue.SimpleQueue = queue.SimpleQueue()
        self.last_status: dict | None = None
        self.step_progress = StepProgressBook()  # what a long step says as it runs
        self.started_s = time.monotonic()  # reset when the processes start
        self.stop_signal: int | None = None
        self.interruptible = False  # a signal raises Interrupted only while the run goes
        # A status comes at most every 0.5 s: draw each; into a log, one every 10 % (or 30 s).
        self.progress = Progress(stream=sys.stdout, redraw_s=0.0, log_every=0.1)
        self.resumed: dict | None = None  # the checkpoint's manifest, when resuming

    @classmethod
    def resuming(cls, run_dir: str | Path, show_progress: bool = True,
                 live: LiveOptions | None = None) -> Launcher:
        """The run of `run_dir` again, to go on from its last whole checkpoint: the same
        scenario (refused if its file now resolves differently), directory and run id."""
        run_dir = Path(run_dir)
        record = resume_mod.read_run_record(run_dir)
        launcher = cls(record["scenario_path"], run_dir, record["no_aero"], show_progress, live)
        resume_mod.check_same_scenario(run_dir, launcher.scenario)
        launcher.run_id = record["run_id"]  # the recording's channels stay those of one run
        launcher.resumed = {}  # chosen in run(), once nothing else can fail first
        return launcher

    # -- Processes.
    def _start(self, name: str, args: list[str], extra_env: dict[str, str] | None = None) -> None:
        log_path = self.run_dir / "logs" / f"{name}.log"
        log = open(log_path, "ab" if self.resumed is not None else "wb")  # a resume adds to it
        # JETTISON_RUN_DIR: where a service writes files of its own (the CFD's volume snapshots).
        env = {**os.environ, "PYTHONUNBUFFERED": "1", "PYTHONPATH": absolute_pythonpath(),
               checkpoint.RUN_DIR_ENV: str(self.run_dir.resolve()), **(extra_env or {})}
        popen = subprocess.Popen(service_command(*args), stdout=log, stderr=subprocess.STDOUT,
                                 cwd=self.run_dir, env=env, start_new_session=True)
        self.processes.append(Process(name, popen, log_path))

    def _start_all(self, endpoint: str) -> None:
        common = ["--scenario", str(self.scenario_path), "--run-id", self.run_id]
        if self.no_aero:
            common.append("--no-aero")
        connect = ["--connect", endpoint]
        self._start("recorder", ["recorder", *common, *connect, "--out",
                                 str((self.run_dir / "run.mcap").resolve())])
        for name, part in self.scenario["participants"].items():
            if part["launch"]:
                self._start(name, [name, *common, *connect])
            else:
                print(f"waiting for {name!r}: start it with `jettison service {name} "
                      f"--run-id {self.run_id} --connect {endpoint}`", flush=True)
        observers = ["--observer", "recorder"]
        if self.live is not None:  # awaited before step 0, so that the viewer sees the run from t0
            self._start("live", ["live", *common, *connect], self.live.env())
            observers += ["--observer", "live"]
            print(f"live view: open Foxglove and connect to {self.live.url}"
                  + (" (the run starts when it subscribes)" if self.live.wait else ""), flush=True)
        if self.resumed and self.resumed["after_step"] >= 0:
            observers += ["--resume", str((self.run_dir / resume_mod.RESUME_FILE).resolve())]
        self._start("coordinator", ["coordinator", *common, "--listen", endpoint, *observers])

    def _terminate_all(self) -> None:
        """Stop everyone in order, the recorder last, once it has drained (teardown.py)."""
        teardown.stop_all(self.processes)

    def _by_name(self, name: str) -> Process:
        return next(p for p in self.processes if p.name == name)

    # -- Progress from the coordinator's status topic.
    def _on_status(self, sample) -> None:
        self.status_queue.put(sample.payload.to_bytes())

    def _show_status(self) -> None:
        self.step_progress.take()  # shown with the next status (every 0.5 s, also while a step runs)
        while True:
            try:
                status = messages.decode_checked(self.status_queue.get_nowait(), "jettison.RunStatus")
            except queue.Empty:
                break
            except messages.MessageError:
                continue  # not the coordinator's: its receivers report it on events/bus
            if status["sender"] != "coordinator":
                continue
            self.last_status = status
            if self.show_progress:
                state = self.last_status["state"]
                line = progress_line(self.last_status, time.monotonic() - self.started_s,
                                     self.step_progress.of_step(-1))
                self.progress.show(line, self.last_status["progress"],
                                   state, final=state in ("completed", "failed", "interrupted"))

    # -- The run.
    def run(self) -> RunResult:
        (self.run_dir / "logs").mkdir(parents=True, exist_ok=True)
        if self.resumed is None:
            (self.run_dir / "scenario.json").write_text(json.dumps(self.scenario, indent=2))
            (self.run_dir / resume_mod.RUN_FILE).write_text(
                resume_mod.run_record(self.scenario_path, self.no_aero, self.run_id))
        else:
            self._prepare_resume()
        endpoint = f"tcp/127.0.0.1:{transport.free_tcp_port()}"
        self.endpoint = endpoint
        # Anyone may attach an observer to the live run with these two values.
        (self.run_dir / "bus.json").write_text(json.dumps({"run_id": self.run_id,
                                                           "connect": endpoint}))
        started = self.started_s = time.monotonic()
        with signals_interrupt(self), transport.open_session(connect=[endpoint]) as session:
            sub = session.declare_subscriber(topics.key(self.run_id, topics.STATUS), self._on_status)
            progress_sub = session.declare_subscriber(topics.key(self.run_id, STEP_PROGRESS),
                                                      self.step_progress.on_sample)
            try:
                self.interruptible = True
                if self.stop_signal:  # it came while the session opened
                    raise Interrupted(signal.Signals(self.stop_signal).name)
                self._start_all(endpoint)
                error = self._supervise()
            except Interrupted as stop:
                error = f"interrupted by {stop}"
            finally:
                self.interruptible = False
                self._terminate_all()
                sub.undeclare()
                progress_sub.undeclare()
            self._show_status()
            wall = time.monotonic() - started
            return self._finish(error, wall)

    def _supervise(self) -> str:
        """Wait for the coordinator; returns '' on success, else what went wrong."""
        coordinator = self._by_name("coordinator")
        while coordinator.popen.poll() is None:
            self._show_status()
            failed = [p for p in self.processes if p.popen.poll() not in (None, 0)]
            if failed:
                return self._failure(failed)
            time.sleep(0.1)
        self._show_status()
        if coordinator.popen.returncode != 0:
            return self._failure([coordinator])
        return self._await_others()

    def _failure(self, failed: list[Process]) -> str:
        """Give the coordinator a moment to name the cause, then stop everyone."""
        coordinator = self._by_name("coordinator")
        try:
            coordinator.popen.wait(timeout=FAILURE_NOTICE_S)
        except subprocess.TimeoutExpired:
            pass
        # The coordinator's failed status may still be on its way to us.
        deadline = time.monotonic() + 1.0
        while (self.last_status or {}).get("state") != "failed" and time.monotonic() < deadline:
            self._show_status()
            time.sleep(0.05)
        # Its status message can be lost when it exits at once; its log keeps the cause.
        reason = (self.last_status or {}).get("error") or coordinator_reason(coordinator.log_path)
        names = ", ".join(f"{p.name} {exit_text(p.popen.returncode)}" for p in failed)
        tail = "; ".join(f"{p.name}: {last_line(p.log_path)}" for p in failed
                         if p.name != "coordinator")
        return reason or names + (f" ({tail})" if tail else "")

    def _await_others(self) -> str:
        deadline = time.monotonic() + AFTER_COORDINATOR_S
        for proc in self.processes:
            try:
                proc.popen.wait(timeout=max(deadline - time.monotonic(), 0.01))
            except subprocess.TimeoutExpired:
                return f"{proc.name} did not exit after the run completed"
            if proc.popen.returncode != 0:
                return f"{proc.name} {exit_text(proc.popen.returncode)}: {last_line(proc.log_path)}"
        return ""

    def _finish(self, error: str, wall_s: float) -> RunResult:
        status = "interrupted" if error.startswith("interrupted") else "failed" if error else "completed"
        mcap_path = self.run_dir / "run.mcap"
        summary = summary_mod.build(mcap_path, self.scenario, status, error, wall_s)
        if self.resumed:
            summary["resumed"] = self._resumes()
        (self.run_dir / "summary.json").write_text(summary_mod.to_json(summary))
        return RunResult(self.run_dir, status, error, summary,
                         self.stop_signal if status == "interrupted" else None)


    def _prepare_resume(self) -> None:
        manifest, earlier = resume_mod.prepare(self.run_dir)
        if manifest is None:
            t0 = self.scenario["run"]["t_start"]
            manifest = {"step": -1, "t": t0}
            checkpoint.remove_all(self.run_dir)  # none of them is of use, and the run makes anew
            print(f"{self.run_dir}: the recording holds no whole checkpoint (the run died in its "
                  f"first steps): starting again from t = {t0:g} s", flush=True)
        else:
            print(f"resuming {self.run_dir} after step {manifest['step']} "
                  f"(t = {summary_mod.tidy_time(manifest['t'])} s)", flush=True)
        print(f"  the recording so far is kept as {earlier.name}", flush=True)
        self.resumed = {"after_step": manifest["step"], "t": summary_mod.tidy_time(manifest["t"]),
                        "earlier_recording": earlier.name}

    def _resumes(self) -> list[dict]:
        """Every resume of this run directory so far, this one last (summary.json)."""
        earlier_path = self.run_dir / "summary.json"
        try:
            earlier = json.loads(earlier_path.read_text()).get("resumed", [])
        except (OSError, ValueError):
            earlier = []
        return [*earlier, self.resumed]


def exit_text(returncode: int) -> str:
    """'exited with 1', or 'was killed by SIGKILL' for Popen's negative codes."""
    if returncode < 0:
        try:
            return f"was killed by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"was killed by signal {-returncode}"
    return f"exited with {returncode}"


def absolute_pythonpath() -> str:
    """The services run in the run directory: `PYTHONPATH=.` must keep meaning here."""
    parts = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    return os.pathsep.join(str(Path(p).resolve()) for p in parts)


def progress_line(status: dict, elapsed_s: float | None = None,
                  initial: list[dict] | None = None) -> str:
    """The run's status in one line; before the first step is done (the initial stage,
    e.g. a CFD's t = 0 steady flow) it says so, with the time spent, instead of 0 %, and
    what the participants still at work report (`initial`: their StepProgress of step -1)."""
    state, p, eta = status["state"], status["progress"], status["eta_s"]
    line = f"[{state}] t = {status['t']:.4f} s of {status['t_end']:g} s ({100 * p:5.1f} %)"
    if state == "running" and eta >= 0:
        line += f", about {eta:.0f} s left"
    elif state == "running" and p == 0.0 and initial and elapsed_s is not None:
        line += f", initial stage {elapsed_s:.0f} s, " + "; ".join(describe(m) for m in initial)
    elif state == "running" and p == 0.0 and elapsed_s is not None:
        line += f", initial stage (t = 0 outputs, e.g. the steady flow): {elapsed_s:.0f} s"
    if status["error"]:
        line += f": {status['error']}"
    return line


def last_line(path: Path) -> str:
    try:
        lines = [ln for ln in path.read_text(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return ""
    return lines[-1] if lines else ""


def coordinator_reason(path: Path) -> str:
    """The cause the coordinator logged last ("run failed: <cause>"), or ''. Its status
    may not reach the launcher: a run can fail before the launcher's routes exist."""
    try:
        lines = path.read_text(errors="replace").splitlines()
    except OSError:
        return ""
    for line in reversed(lines):
        _, found, cause = line.partition("run failed: ")
        if found:
            return cause.strip()
    return ""
