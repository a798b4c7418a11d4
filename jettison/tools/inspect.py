"""`jettison inspect RUN.mcap`: what a run file holds and whether it is whole.

Topics with message counts and schemas, the wall-clock and simulated time spans,
the participants (from their ready and leave messages), the scenario, the events,
and two completeness checks: the MCAP summary and footer exist (the recorder
finished the file), and the recorder's `completeness` metadata record (messages
the coordinator counted as published that never reached the recorder). Records that
cannot be used (undecodable, not fitting their schema, or refused on arrival and kept
under rejected/<key>) are counted under `skipped` and do not make the file whole.
"""

from __future__ import annotations

import json
from pathlib import Path

from jettison.interface import topics
from jettison.interface.mcap_reader import is_complete, usable

from .progress import Progress
from .runfile import check_readable, iter_raw, read_metadata, split_key, total_messages

DECODED = ("coord/step", "coord/status", "participants/*/ready", "participants/*/leave",
           "events/*")


def _blank_report(path: Path) -> dict:
    return {"file": str(path), "run_ids": [], "topics": {}, "messages": 0, "damaged_tail": None,
            "log_time_ns": None, "sim_time_s": None, "participants": {}, "events": [],
            "final_status": None, "skipped": {}}


def _note_participant(report: dict, suffix: str, message: dict) -> None:
    name = suffix.split("/")[1]
    entry = report["participants"].setdefault(name, {"stage": None, "observer": None,
                                                     "software": "", "pid": None, "left": None})
    if suffix.endswith("/ready"):
        entry.update(stage=message["stage"], observer=message["observer"],
                     software=message["software"], pid=message["pid"])
    else:
        entry["left"] = message["reason"]


def _note_decoded(report: dict, suffix: str, message: dict, span: list) -> None:
    if suffix == topics.STEP:
        span[0] = min(span[0], message["t"])
        span[1] = max(span[1], message["t"] + message["dt"])
    elif suffix == topics.STATUS:
        report["final_status"] = {"state": message["state"], "error": message["error"]}
    elif suffix.startswith("participants/"):
        _note_participant(report, suffix, message)
    else:
        report["events"].append({"t": message["event_t"], "kind": message["kind"],
                                 "name": message["name"], "source": suffix.split("/", 1)[1]})


def _note_record(report: dict, topic: dict, rec, span: list) -> None:
    """Check every record (a record that cannot be used is counted, not shown) and note
    what the report shows: a topic's schema, the decoded topics."""
    decoded = any(topics.matches(p, rec.suffix) for p in DECODED)
    message, _why = usable(rec.suffix, rec.data)
    if message is None:
        report["skipped"][rec.suffix] = report["skipped"].get(rec.suffix, 0) + 1
        topic["schema"] = topic["schema"] or "(unusable)"
        return
    topic["schema"] = topic["schema"] or message["schema"]
    if decoded:
        _note_decoded(report, rec.suffix, message, span)


def scan(path: str | Path, show_progress: bool = False) -> dict:
    """Everything `inspect` shows, as a dict (also what `--json` prints)."""
    path = check_readable(path)
    report = _blank_report(path)
    progress = Progress("inspect", total_messages(path), show_progress)
    span, log_span, run_ids = [float("inf"), float("-inf")], [None, None], set()
    damage = []
    for n, rec in enumerate(iter_raw(path, on_damage=damage.append), start=1):
        run_ids.add(split_key(rec.topic)[0])
        topic = report["topics"].setdefault(rec.suffix, {"messages": 0, "schema": None})
        topic["messages"] += 1
        log_span[0] = rec.log_time_ns if log_span[0] is None else min(log_span[0], rec.log_time_ns)
        log_span[1] = rec.log_time_ns if log_span[1] is None else max(log_span[1], rec.log_time_ns)
        _note_record(report, topic, rec, span)
        progress.update(n)
    progress.close()
    report["messages"] = sum(t["messages"] for t in report["topics"].values())
    report["run_ids"] = sorted(run_ids)
    report["log_time_ns"] = log_span if log_span[0] is not None else None
    report["sim_time_s"] = span if span[0] <= span[1] else None
    report["events"].sort(key=lambda e: e["t"])
    report["damaged_tail"] = f"{type(damage[0]).__name__}: {damage[0]}" if damage else None
    report.update(_file_checks(path))
    return report


def _file_checks(path: Path) -> dict:
    """The finished-file check, the recorder's completeness record and the scenario."""
    metadata = read_metadata(path)
    out = {"complete": is_complete(path), "completeness": None, "scenario": None}
    if "completeness" in metadata:
        rec = metadata["completeness"]
        out["completeness"] = {"status": rec.get("status"),
                               "expected_known": rec.get("expected_known") == "True",
                               "missing": json.loads(rec.get("missing", "{}"))}
    if "scenario" in metadata:
        out["scenario"] = json.loads(metadata["scenario"]["json"])
    return out


def is_whole(report: dict) -> bool:
    """Finished file, and the recorder received every message counted as published."""
    c = report["completeness"]
    return bool(report["complete"] and c and c["expected_known"] and not c["missing"]
                and not report["skipped"])


def format_report(report: dict) -> str:
    lines = [f"file        {report['file']}"]
    lines += _scenario_lines(report.get("scenario"))
    lines.append(f"run id      {', '.join(report['run_ids']) or '-'}")
    lines += _span_lines(report)
    lines.append(f"complete    {_completeness_text(report)}")
    if report["skipped"]:
        lost = ", ".join(f"{k}: {n}" for k, n in sorted(report["skipped"].items()))
        lines.append(f"skipped     {sum(report['skipped'].values())} records that cannot be used "
                     f"(undecodable, not fitting their schema, or rejected on arrival): {lost}")
    lines.append(f"\nparticipants ({len(report['participants'])})")
    for name, p in sorted(report["participants"].items()):
        role = "observer" if p["observer"] else f"stage {p['stage']}"
        lines.append(f"  {name:<20} {role:<10} {p['software']:<24} pid {p['pid']}  "
                     f"left: {p['left'] or '-'}")
    lines.append(f"\ntopics ({len(report['topics'])}, {report['messages']} messages)")
    for suffix, t in sorted(report["topics"].items()):
        lines.append(f"  {suffix:<36} {t['messages']:>8}  {t['schema']}")
    lines.append(f"\nevents ({len(report['events'])})")
    for e in report["events"]:
        lines.append(f"  {e['t']:12.6f} s  {e['kind']:<16} {e['name']}")
    return "\n".join(lines)


def _scenario_lines(scenario: dict | None) -> list[str]:
    if scenario is None:
        return ["scenario    (no scenario metadata)"]
    run = scenario["run"]
    return [f"scenario    {run['name']}: t {run['t_start']} .. {run['t_end']} s, "
            f"dt {run['coupling_dt']} s, reference body {run['reference_body'] or '(world)'}",
            f"bodies      {', '.join(scenario.get('bodies', {}))}"]


def _span_lines(report: dict) -> list[str]:
    out = []
    if report["sim_time_s"]:
        t0, t1 = report["sim_time_s"]
        out.append(f"sim time    {t0:.6f} .. {t1:.6f} s")
    if report["log_time_ns"]:
        a, b = report["log_time_ns"]
        out.append(f"wall time   {(b - a) / 1e9:.3f} s recorded")
    if report["final_status"]:
        s = report["final_status"]
        out.append(f"run status  {s['state']}" + (f" ({s['error']})" if s["error"] else ""))
    return out


def _completeness_text(report: dict) -> str:
    footer = "file finished (summary and footer)" if report["complete"] else \
        "file NOT finished (no summary/footer: the recorder died?)"
    if report.get("damaged_tail"):
        footer += ", read up to a damaged record"
    c = report["completeness"]
    if c is None:
        return f"{footer}; no completeness record"
    if not c["expected_known"]:
        return f"{footer}; recorder never saw the final count (status {c['status']})"
    if c["missing"]:
        lost = ", ".join(f"{k}: {n}" for k, n in sorted(c["missing"].items()))
        return f"{footer}; MISSING {sum(c['missing'].values())} messages ({lost})"
    return f"{footer}; every published message recorded (status {c['status']})"


def cmd_inspect(args) -> int:
    report = scan(args.mcap, show_progress=not args.quiet and not args.json)
    if args.json:
        report = {k: v for k, v in report.items() if k != "scenario" or args.scenario}
        print(json.dumps(report, indent=2, default=str))
    else:
        print(format_report(report))
        if args.scenario and report["scenario"] is not None:
            print("\nscenario (resolved)\n" + json.dumps(report["scenario"], indent=2))
    return 0 if is_whole(report) else 1


def add_cli(subparsers) -> None:
    p = subparsers.add_parser("inspect", help="topics, counts, time span, participants, events "
                                              "and completeness of a run's MCAP file")
    p.add_argument("mcap", help="the run's MCAP file (run.mcap)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--scenario", action="store_true", help="also print the resolved scenario")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=cmd_inspect)

