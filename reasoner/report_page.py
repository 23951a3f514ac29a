"""An episode's report as one self-contained HTML page (``report --html``, ``run --html``).

The page holds: the heading and the score, the camera frames with the detections drawn and
labelled, the world-model picture (:mod:`reasoner.picture`), each decision of the query machine
in order with the rule atoms that made it and the queries it read, the skills run, the
detections and the hypotheses. Every image is embedded in the page as a ``data:`` URI, so the
one file can be mailed or archived; nothing is written beside it.

The frames come from whoever knows them: a run hands its captured frames over (drawn PNGs); a
stored task has the files its run saved with ``--save-images`` recorded in the world model
(:func:`stored_frames`), and the page shows those that still exist and says how many do not.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pyoxigraph import NamedNode

from reasoner.output import check_writable
from reasoner.picture import render, require_dot, world_picture
from reasoner.report import Report, short
from reasoner.vocabulary import local_name
from reasoner.world_model import WorldModel
from reasoner.world_model.views import DecisionView, decisions, frame_files


def check_page(path: Path) -> Path:
    """``path``, if a report page can be written there and its picture drawn: checked before the
    work (an episode, reading a store) starts.

    Raises:
        InputError: a path that cannot be written.
        reasoner.picture.MissingProgramError: Graphviz's ``dot`` is not installed.
    """
    require_dot()
    return check_writable(path)


@dataclass(frozen=True)
class PageFrame:
    """A camera frame for the page: a caption and the PNG of the image with detections drawn."""

    caption: str
    png: bytes


def stored_frames(wm: WorldModel, task: NamedNode) -> tuple[list[PageFrame], list[str]]:
    """The frames ``task``'s run saved (``--save-images``), read from their recorded files.

    Returns:
        The frames whose files exist, and the files that are missing (moved or deleted).
    """
    frames, missing = [], []
    for execution, file in frame_files(wm, task):
        path = Path(file)
        try:
            data = path.read_bytes()
        except OSError:
            missing.append(file)
            continue
        frames.append(PageFrame(f"{short(execution.value)}, {path.name}", data))
    return frames, missing


_QUOTED_IRI = re.compile(r'"(https?://[^"]*)"')


def short_atom(atom: str) -> str:
    """An atom with its IRIs shortened (``next("…/skill/b","…/family/1/hypothesis/1",…)`` →
    ``next(skill/b, family/1/hypothesis/1, …)``).

    Example:
        >>> short_atom('refuted("https://w3id.org/hypograph/run/ab12/family/1/hypothesis/1",'
        ...            '"https://w3id.org/hypograph/plant/p/truss1")')
        'refuted(family/1/hypothesis/1,truss1)'
    """
    return _QUOTED_IRI.sub(lambda m: short(m.group(1)), atom)


def _data_uri(mime: str, data: bytes) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode()}"


def _table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """An HTML table; the cells are HTML already (escaped by the caller)."""
    out = ["<table><thead><tr>", *(f"<th>{h}</th>" for h in head), "</tr></thead><tbody>"]
    out += ["<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows]
    return "\n".join([*out, "</tbody></table>"])


def _e(value: Any) -> str:
    return html.escape(str(value))


def _score(report: Report) -> str:
    ev = report.get("evaluation")
    if not ev:
        return "<p>No score: the world model holds no ground truth for this task.</p>"
    a = report.get("after_skill_a", {})
    rows = [["after Skills A and B", _e(ev["outcome"]), f"{ev['precision']:.2f}",
             f"{ev['recall']:.2f}"]]
    if a:
        rows.append(["after Skill A alone", "", f"{a['precision']:.2f}", f"{a['recall']:.2f}"])
    truth = ", ".join(f"{g['truss'] or 'extra'} at z {g['position'][2]:.3f} m"
                      for g in report.get("ground_truth", []))
    return _table(["", "outcome", "precision", "recall"], rows) + \
        (f"<p>Ground truth: {_e(truth)}.</p>" if truth else "")


def _decisions(views: Sequence[DecisionView]) -> str:
    rows = []
    for d in views:
        atoms = "<br>".join(f"<code title=\"{_e(a)}\">{_e(short_atom(a))}</code>" for a in d.atoms)
        rows.append([str(d.sequence), _e(d.status), _e(", ".join(d.rule_files) or "—"),
                     atoms or "—", _e(", ".join(d.queries) or "—")])
    return _table(["#", "status", "rules", "atoms derived", "queries read"], rows) if rows \
        else "<p>No decision recorded.</p>"


def _hypotheses(report: Report) -> str:
    rows = [[_e(short(h["id"])), _e(h["state"]),
             _e(", ".join(f"{short(d)} → {local_name(t)}" for d, t in h["associations"].items())
                or "(nothing associated)")]
            for h in report["hypotheses"]]
    return _table(["hypothesis", "state", "associations"], rows) if rows else "<p>None.</p>"


def _skills_and_detections(report: Report) -> str:
    skills = [[str(i), _e(s["skill"]),
               _e(f"{local_name(s['truss'])} under {short(s['hypothesis'])}" if "truss" in s
                  else "the region of interest"),
               f"{s['viewpoints']}/{s['planned_viewpoints']}", _e(", ".join(s["events"]))]
              for i, s in enumerate(report["skills"], 1)]
    detections = [[_e(short(d["id"])), *(f"{v:.3f}" for v in d["position"]), str(d["tomatoes"]),
                   _e(short(d["execution"]))] for d in report["detections"]]
    return ("<h2>Skills</h2>\n" + _table(["#", "skill", "looking for", "viewpoints", "events"],
                                          skills)
            + "\n<h2>Detections (robot frame, m)</h2>\n"
            + (_table(["detection", "x", "y", "z", "tomatoes", "made by"], detections)
               if detections else "<p>None.</p>"))


def _frames(frames: Sequence[PageFrame], missing: Sequence[str]) -> str:
    if not frames:
        text = "<p>No camera frames: "
        text += (f"the {len(missing)} saved frame file(s) recorded for this task no longer exist "
                 f"(the first: {_e(missing[0])}).</p>" if missing else
                 "none were saved for this task (a run with --save-images DIR records them "
                 "for this page).</p>")
        return text
    figures = [f"<figure><img src=\"{_data_uri('image/png', f.png)}\" alt=\"{_e(f.caption)}\">"
               f"<figcaption>{_e(f.caption)}</figcaption></figure>" for f in frames]
    note = (f"<p>{len(missing)} saved frame file(s) no longer exist (the first: "
            f"{_e(missing[0])}).</p>" if missing else "")
    return note + "<div class=\"frames\">\n" + "\n".join(figures) + "\n</div>"


_STYLE = """
body { font-family: sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
code { font-size: 0.85em; }
.frames { display: flex; flex-wrap: wrap; gap: 0.6em; }
figure { margin: 0; } figcaption { font-size: 0.8em; color: #555; }
.frames img { width: 320px; image-rendering: pixelated; border: 1px solid #ccc; }
img.picture { max-width: 100%; border: 1px solid #ddd; }
"""


def page(wm: WorldModel, task: NamedNode, report: Report, frames: Sequence[PageFrame],
         missing: Sequence[str] = ()) -> bytes:
    """The report page of ``task`` (``report``: its report, scored if it can be) as UTF-8 HTML.

    Raises:
        reasoner.picture.MissingProgramError: Graphviz's ``dot`` is not installed.
    """
    svg = render(world_picture(wm, task), "svg")
    if "scenario" in report:
        title = (f"scenario {report['scenario']}, episode {report['episode']} "
                 f"(seed {report['seed']}), plant {report['plant']}")
    else:
        title = f"task {local_name(task)}, plant {report['plant']}"
    conclusion = report["conclusion"]
    concluded = (f"concluded {short(conclusion['hypothesis'])}: " + ", ".join(
        f"{local_name(t)} at z {p[2]:.3f} m" for t, p in conclusion["trusses"].items())
        if conclusion else f"no conclusion (status {report['status']})")
    parts = [
        "<!DOCTYPE html>", "<html lang=\"en\"><head><meta charset=\"utf-8\">",
        f"<title>{_e(title)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{_e(title)}</h1>",
        f"<p>Task <code>{_e(task.value)}</code>: status <b>{_e(report['status'])}</b>, "
        f"{report['viewpoints']} viewpoints; {_e(concluded)}.</p>",
        "<h2>Score</h2>", _score(report),
        "<h2>Camera frames</h2>", _frames(frames, missing),
        "<h2>World model</h2>",
        f"<img class=\"picture\" src=\"{_data_uri('image/svg+xml', svg)}\" "
        "alt=\"the world model: plant model, detections and hypotheses\">",
        "<h2>Decisions</h2>", _decisions(decisions(wm, task)),
        "<h2>Hypotheses</h2>", _hypotheses(report),
        _skills_and_detections(report),
        "</body></html>",
    ]
    return ("\n".join(parts) + "\n").encode()
