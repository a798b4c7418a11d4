"""The report's self-contained HTML page: every figure embedded as a base64 PNG."""

from __future__ import annotations

import base64
from html import escape

from .figures import Figure
from .histories import RunHistory

STYLE = """body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}
table{border-collapse:collapse;font-size:0.85em}td,th{border:1px solid #ccc;padding:2px 6px}
figure{margin:1.5em 0}img{max-width:100%}figcaption{font-size:0.9em;color:#444}
.note{color:#666;font-size:0.85em}"""


def _runs_table(runs: list[RunHistory], csv_names: list[str], recording: list[str]) -> str:
    rows = "".join(
        f"<tr><td>{escape(r.label)}</td><td>{escape(str(r.path))}</td>"
        f"<td>{len(r.t)}</td><td>{(r.t[-1] if len(r.t) else float('nan')):.4f}</td>"
        f"<td>{escape(r.reference_body or 'world')}</td>"
        f"<td>{escape(state)}</td><td><a href=\"{escape(c)}\">{escape(c)}</a></td></tr>"
        for r, c, state in zip(runs, csv_names, recording, strict=True))
    return ("<table><tr><th>run</th><th>file</th><th>steps</th><th>final t [s]</th>"
            "<th>reference</th><th>recording</th><th>time histories</th></tr>"
            f"{rows}</table>")


def _events_table(runs: list[RunHistory]) -> str:
    rows = "".join(f"<tr><td>{escape(r.label)}</td><td>{e['t']:.6f}</td>"
                   f"<td>{escape(e['kind'])}</td><td>{escape(e['name'])}</td></tr>"
                   for r in runs for e in r.events)
    if not rows:
        return "<p class=\"note\">No events recorded.</p>"
    return f"<table><tr><th>run</th><th>t [s]</th><th>kind</th><th>name</th></tr>{rows}</table>"


def _figure_html(figure: Figure, png: bytes) -> str:
    data = base64.b64encode(png).decode("ascii")
    note = f"<p class=\"note\">{escape(figure.note)}</p>" if figure.note else ""
    return (f"<figure id=\"{escape(figure.name)}\"><img alt=\"{escape(figure.name)}\" "
            f"src=\"data:image/png;base64,{data}\"><figcaption>{escape(figure.title)}"
            f"</figcaption>{note}</figure>")


def build_page(runs: list[RunHistory], figures: list[tuple[Figure, bytes]], notes: list[str],
               csv_names: list[str], recording: list[str]) -> str:
    title = "jettison report: " + ", ".join(r.label for r in runs)
    contents = "".join(f"<li><a href=\"#{escape(f.name)}\">{escape(f.title)}</a></li>"
                       for f, _png in figures)
    notes_html = "".join(f"<li>{escape(n)}</li>" for n in notes)
    return "\n".join([
        "<!DOCTYPE html>", "<html lang=\"en\"><head><meta charset=\"utf-8\">",
        f"<title>{escape(title)}</title><style>{STYLE}</style></head><body>",
        f"<h1>{escape(title)}</h1>", "<h2>Runs</h2>", _runs_table(runs, csv_names, recording),
        "<h2>Events</h2>", _events_table(runs), "<h2>Figures</h2>", f"<ol>{contents}</ol>",
        *(_figure_html(f, png) for f, png in figures),
        "<h2>Left out</h2>" if notes else "", f"<ul class=\"note\">{notes_html}</ul>" if notes else "",
        "</body></html>"])
