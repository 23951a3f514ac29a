"""The world model of a task as a picture, like the paper's Fig. 6 (``hypograph graph``).

What is drawn: the plant model (its frames, the plant, the stem, the trusses and the leaf deck,
and the geometric connections between them with their values and ranges, each pointing to the
frame it is expressed in), the localisation that places the plant frame in the robot base frame,
the truss detections grouped by the skill execution that made them, and the hypotheses of the
newest family with their associations (each a small help-vertex between a detection and a model
truss, as in the paper), plus every hypothesis refuted on the way, dimmed, with the region seen
empty that refuted it. Everything comes from the world model (:mod:`reasoner.world_model.views`
and the world model's own readers); this module only draws, with Graphviz (the ``graphviz``
package builds the DOT source; its ``dot`` program lays it out).

Example:
    >>> from reasoner.world_model import WorldModel
    >>> wm = WorldModel()
    >>> task = wm.start_task(wm.load_plant("three_truss"), "nothing done yet")
    >>> source = dot_source(world_picture(wm, task))
    >>> "truss1OnStem" in source and "z 0.30–0.45 m" in source
    True
"""

from __future__ import annotations

import html
import shutil
from dataclasses import dataclass
from pathlib import Path

import graphviz
from pyoxigraph import NamedNode

from reasoner.errors import HypographError, InputError
from reasoner.records import Detection, ExecutionInfo, HypothesisInfo
from reasoner.report import short
from reasoner.vocabulary import ROBOT_FRAME, local_name
from reasoner.world_model import WorldModel
from reasoner.world_model.views import (
    Connection,
    ModelObject,
    RefutationView,
    plant_model,
    refutations,
)

FORMATS = {".svg": "svg", ".png": "png", ".html": "html", ".dot": "dot"}
"""What ``hypograph graph --out FILE`` writes, by the file's suffix."""

_COLOURS = ("#1f77b4", "#ff7f0e", "#9467bd", "#17becf", "#8c564b", "#e377c2", "#bcbd22")
_DIM = "#b0b0b0"
_KIND_STYLE = {
    "Frame": {"shape": "ellipse", "style": "dashed"},
    "Plant": {"shape": "box", "style": "rounded,filled", "fillcolor": "#e8f5e9"},
    "Stem": {"shape": "box", "style": "rounded,filled", "fillcolor": "#c8e6c9"},
    "Truss": {"shape": "box", "style": "rounded,filled", "fillcolor": "#ffcdd2"},
    "LeafDeck": {"shape": "box", "style": "rounded,filled", "fillcolor": "#a5d6a7"},
}


class MissingProgramError(HypographError):
    """A program the command needs (Graphviz's ``dot``) is not installed."""


@dataclass(frozen=True)
class HypothesisView:
    """A hypothesis as drawn: its state and what it associates and leaves out."""

    info: HypothesisInfo
    associations: dict[NamedNode, NamedNode]
    outliers: tuple[NamedNode, ...]


@dataclass(frozen=True)
class WorldPicture:
    """What the picture of a task shows, read from the world model."""

    task: NamedNode
    plant: str
    status: str
    objects: list[ModelObject]
    connections: list[Connection]
    executions: list[ExecutionInfo]
    detections: list[Detection]
    hypotheses: list[HypothesisView]
    refutations: list[RefutationView]


def world_picture(wm: WorldModel, task: NamedNode) -> WorldPicture:
    """Read what the picture of ``task`` shows: the hypotheses of its newest family and every
    hypothesis refuted on the way (as ``hypograph report`` lists them)."""
    (info,) = wm.tasks(task)
    objects, connections = plant_model(wm, info.plant)
    every = wm.hypotheses(task)
    latest = max((h.family_sequence for h in every), default=0)
    shown = [HypothesisView(h, wm.associations(h.iri), tuple(wm.outliers(h.iri)))
             for h in every if h.family_sequence == latest or h.state == "refuted"]
    status = "done" if wm.conclusion(task) is not None else info.status
    return WorldPicture(task, info.plant, status, objects, connections, wm.executions(task),
                        wm.detections(task), shown, refutations(wm, task))


def _name(iri: NamedNode) -> str:
    # a node name without ':' (DOT reads "a:b" in an edge as node a, port b)
    return short(iri.value).replace(":", "_")


def _metres(lo: float, hi: float) -> str:
    return f"{lo:.2f}–{hi:.2f} m"


def _connection_label(c: Connection) -> str:
    v = c.values
    lines = [local_name(c.iri)]
    if "zMin" in v and "zMax" in v:
        lines.append(f"z {_metres(v['zMin'], v['zMax'])}")
    if "radialMin" in v and "radialMax" in v:
        lines.append(f"r {_metres(v['radialMin'], v['radialMax'])}")
    xyz = [f"{k} {v[k]:.2f}" for k in ("x", "y", "z") if k in v]
    if xyz:
        lines.append(" ".join(xyz) + " m")
    return "\n".join(lines)


def _object_label(o: ModelObject) -> str:
    name = "robot base frame" if o.iri == ROBOT_FRAME else local_name(o.iri)
    return f"{name}\nrank {o.rank}" if o.rank is not None else name


def _execution_label(e: ExecutionInfo) -> str:
    skill = local_name(e.skill).upper()
    target = f" for {local_name(e.target)}" if e.target is not None else ""
    events = ", ".join(x.replace("_", " ") for x in e.events if x != "completed")
    return (f"{short(e.iri.value)}: Skill {skill}{target}\n{e.reached}/{e.viewpoints} viewpoints"
            + (f", {events}" if events else ""))


def dot_graph(picture: WorldPicture) -> graphviz.Digraph:
    """The picture as a Graphviz graph (DOT), laid out left to right as in Fig. 6: the model,
    the associations with their hypotheses, the detections."""
    g = graphviz.Digraph("world_model", graph_attr={
        "rankdir": "LR", "fontname": "Helvetica", "fontsize": "12", "labelloc": "t",
        "label": f"world model of task {local_name(picture.task)} on plant {picture.plant} "
                 f"(status {picture.status})", "nodesep": "0.25", "ranksep": "0.45"},
        node_attr={"fontname": "Helvetica", "fontsize": "10"},
        edge_attr={"fontname": "Helvetica", "fontsize": "8", "arrowsize": "0.6"})
    with g.subgraph(name="cluster_model") as m:
        m.attr(label=f"plant model and localisation ({picture.plant})", color="#4caf50",
               style="rounded")
        for o in picture.objects:
            m.node(_name(o.iri), _object_label(o), **_KIND_STYLE.get(o.kind, {}))
        kinds = {o.iri.value: o.kind for o in picture.objects}
        for o in picture.objects:
            if o.frame is not None:
                m.edge(_name(o.iri), _name(o.frame), label="has frame", style="dashed",
                       color="#9e9e9e", fontcolor="#757575")
        for c in picture.connections:
            cid = _name(c.iri)
            # a relation between two objects of a kind (a spacing between trusses) does not
            # push its target a column further: the trusses stand in one column, each
            # connection just before its target
            lateral = {} if kinds.get(c.source.value) != kinds.get(c.target.value) else \
                {"constraint": "false"}
            m.node(cid, _connection_label(c), shape="box", style="filled", fillcolor="#fff8e1",
                   color="#e0c068", fontsize="8", margin="0.05,0.02")
            m.edge(_name(c.source), cid, arrowhead="none", color="#a08020", **lateral)
            m.edge(cid, _name(c.target), color="#a08020")
            m.edge(cid, _name(c.frame), style="dotted", color="#c0c0c0", constraint="false",
                   arrowhead="open")
    by_execution: dict[str, list[Detection]] = {}
    for d in picture.detections:
        by_execution.setdefault(d.execution.value, []).append(d)
    regions: dict[str, list[RefutationView]] = {}
    for r in picture.refutations:
        regions.setdefault(r.execution.value, []).append(r)
    for e in picture.executions:
        with g.subgraph(name=f"cluster_{_name(e.iri)}") as x:
            x.attr(label=_execution_label(e), color="#90a4ae", style="rounded", fontsize="9")
            for d in by_execution.get(e.iri.value, []):
                x.node(_name(d.iri), f"{short(d.iri.value)}\nz {d.position[2]:.3f} m, "
                       f"{d.tomatoes} tomatoes", shape="ellipse", style="filled",
                       fillcolor="#e3f2fd")
            seen: set[str] = set()
            for r in regions.get(e.iri.value, []):
                if r.region.value not in seen:
                    seen.add(r.region.value)
                    x.node(_name(r.region), f"{short(r.region.value)}\nseen empty at z "
                           f"{_metres(r.z_min, r.z_max)}", shape="note", style="filled",
                           fillcolor="#ffebee", color="#c62828")
            if not by_execution.get(e.iri.value) and not seen:
                x.node(f"{_name(e.iri)}/nothing", "no detection", shape="plaintext",
                       fontcolor="#78909c")
    for i, h in enumerate(picture.hypotheses):
        _hypothesis(g, h, _COLOURS[i % len(_COLOURS)])
    for r in picture.refutations:
        g.edge(_name(r.region), _name(r.hypothesis),
               label=f"refutes\n(no {local_name(r.truss)})", color="#c62828",
               fontcolor="#c62828", constraint="false")
    return g


def _hypothesis(g: graphviz.Digraph, h: HypothesisView, colour: str) -> None:
    refuted = h.info.state == "refuted"
    colour = _DIM if refuted else colour
    hid = _name(h.info.iri)
    style = {"style": "dashed,filled", "fillcolor": "#f5f5f5", "fontcolor": "#9e9e9e"} \
        if refuted else {"style": "filled,bold" if h.info.state == "confirmed" else "filled",
                         "fillcolor": "#ffffff"}
    g.node(hid, f"{short(h.info.iri.value)}\n{h.info.state}", shape="hexagon", color=colour,
           **style)
    edge_style = "dashed" if refuted else "solid"
    for detection, truss in sorted(h.associations.items(), key=lambda kv: kv[1].value):
        aid = f"{hid}/association/{local_name(detection)}"
        g.node(aid, "", shape="circle", width="0.12", height="0.12", fixedsize="true",
               style="filled", fillcolor=colour, color=colour)
        g.edge(hid, aid, style="dotted", color=colour, arrowhead="none")
        # drawn truss -> association -> detection so that the ranks run model, hypotheses,
        # detections; the arrow points from the detection to the truss it is associated with
        g.edge(_name(truss), aid, color=colour, style=edge_style, dir="back")
        g.edge(aid, _name(detection), color=colour, style=edge_style, arrowhead="none")
    for detection in h.outliers:
        g.edge(hid, _name(detection), label="outlier", style="dotted", color=colour,
               fontcolor=colour, constraint="false")


def dot_source(picture: WorldPicture) -> str:
    """The DOT source of the picture (what ``--out FILE.dot`` writes; no Graphviz needed)."""
    return str(dot_graph(picture).source)


def require_dot() -> None:
    """Raise MissingProgramError, saying how to install it, unless Graphviz's ``dot`` is on PATH."""
    if shutil.which("dot") is None:
        raise MissingProgramError(
            "drawing the world model needs Graphviz's dot program, which is not on PATH "
            "(install Graphviz: apt-get install graphviz, brew install graphviz; or write "
            "--out FILE.dot and lay it out elsewhere)")


def render(picture: WorldPicture, fmt: str) -> bytes:
    """The picture as ``svg``, ``png``, ``html`` (a page holding the SVG) or ``dot`` (source).

    Raises:
        MissingProgramError: a format that needs ``dot`` when Graphviz is not installed.
    """
    if fmt == "dot":
        return dot_source(picture).encode()
    require_dot()
    try:
        data: bytes = dot_graph(picture).pipe(format="png" if fmt == "png" else "svg")
    except graphviz.ExecutableNotFound:
        require_dot()
        raise
    except graphviz.CalledProcessError as error:
        raise HypographError(f"Graphviz's dot failed to draw the world model: "
                             f"{error.stderr.decode(errors='replace').strip() or error}") from None
    if fmt != "html":
        return data
    svg = data.decode()
    svg = svg[svg.find("<svg"):]
    title = f"world model of task {html.escape(local_name(picture.task))}"
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{title}</title></head>\n<body style=\"font-family: sans-serif\">\n"
            f"<h1>{title}</h1>\n{svg}\n</body></html>\n").encode()


def picture_format(path: Path) -> str:
    """The format ``path`` asks for by its suffix.

    Raises:
        InputError: an unknown suffix (naming the ones there are).
    """
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise InputError(f"{path}: cannot tell the picture's format from {path.suffix or 'no suffix'!r}"
                         f" (give a file ending in {', '.join(FORMATS)})")
    return fmt
