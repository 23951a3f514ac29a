"""An episode's camera frames and report page: what ``run --save-images`` and ``run --html``
add to a run, and ``sim --save-images`` to one skill.

The frames are the images the skills captured (:class:`~reasoner.rig_skills.RigSkills` keeps
them when asked), each with the execution it belongs to and that execution's detections as the
world model names them; :mod:`sim.images` draws and saves them, and the files are recorded in
each execution's graph (``hg:imageFile``) so that ``report --store … --html`` finds them later.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from pyoxigraph import NamedNode

from reasoner.output import write_whole
from reasoner.records import Detection
from reasoner.report import Report, short
from reasoner.report_page import PageFrame, page
from reasoner.world_model import WorldModel
from reasoner.world_model.views import frame_file_quads
from sim.images import CameraFrame, draw_detections, png, save_frames
from skills.types import SkillResult


def episode_frames(wm: WorldModel, task: NamedNode, results: Sequence[SkillResult]
                   ) -> list[CameraFrame]:
    """The frames the skills of ``task`` captured (``results``, in order), each with its
    execution and that execution's detections labelled as the world model names them."""
    executions = wm.executions(task)
    detections: dict[str, list[Detection]] = {}
    for d in wm.detections(task, reobservations=True):
        detections.setdefault(d.execution.value, []).append(d)
    frames = []
    for n, result in enumerate(results):
        # the n-th result is the n-th execution: each executor call writes one
        execution = executions[n].iri.value if n < len(executions) else None
        named = detections.get(execution or "", [])
        labelled = tuple(
            (short(named[i].iri.value), named[i].iri.value, d) if i < len(named)
            else (f"truss {i + 1}", None, d)
            for i, d in enumerate(result.detections))
        frames += [CameraFrame(image, result.skill, execution, labelled) for image in result.images]
    return frames


def skill_frames(result: SkillResult) -> list[CameraFrame]:
    """The frames of one skill run alone (``hypograph sim``): no world model names its
    detections, so they are numbered."""
    labelled = tuple((f"truss {i}", None, d) for i, d in enumerate(result.detections, 1))
    return [CameraFrame(image, result.skill, None, labelled) for image in result.images]


def save_episode_frames(wm: WorldModel, folder: Path, frames: Sequence[CameraFrame]) -> list[str]:
    """Save ``frames`` into ``folder`` and record each drawn image's file (absolute) in its
    execution's graph; return the drawn images' files."""
    files = save_frames(folder, frames)
    by_execution: dict[str, list[str]] = {}
    for frame, file in zip(frames, files, strict=True):
        if frame.execution is not None:
            by_execution.setdefault(frame.execution, []).append(str(file.resolve()))
    for execution, names in by_execution.items():
        wm.insert(frame_file_quads(NamedNode(execution), names))
    return [str(f) for f in files]


def caption(frame: CameraFrame, seen: Sequence[int]) -> str:
    """What a frame shows, for the page: its execution, skill, and which of that execution's
    detections it saw (``seen``: how many tomatoes of each)."""
    where = short(frame.execution) if frame.execution else "no execution"
    names = [label for (label, _, _), n in zip(frame.detections, seen, strict=True) if n]
    return f"{where}, Skill {frame.skill}: " + (
        "sees " + ", ".join(names) if names else "none of its detections in view")


def write_page(wm: WorldModel, task: NamedNode, report: Report, frames: Sequence[CameraFrame],
               path: Path) -> None:
    """Write the report page of ``task`` with ``frames`` (drawn in memory) to ``path``."""
    shown = []
    for frame in frames:
        drawn, seen = draw_detections(frame)
        shown.append(PageFrame(caption(frame, seen), png(drawn)))
    write_whole(path, page(wm, task, report, shown))
