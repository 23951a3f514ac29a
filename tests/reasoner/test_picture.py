"""The world-model picture (``reasoner.picture``): the plant model with its ranges, the
detections, the hypotheses with their associations, a refuted one dimmed with the region that
refuted it; read from the world model alone, drawn by Graphviz."""

from __future__ import annotations

import re
import shutil
import xml.etree.ElementTree as ET

import pytest
from pyoxigraph import NamedNode

from reasoner import picture
from reasoner.errors import InputError
from reasoner.records import DetectionRecord, ExecutionRecord, HypothesisRecord, ViewpointRecord
from reasoner.vocabulary import plant_base
from reasoner.world_model import WorldModel

needs_dot = pytest.mark.skipif(shutil.which("dot") is None,
                               reason="Graphviz's dot is not installed (apt-get install graphviz)")
SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture
def episode(any_wm: WorldModel) -> tuple[WorldModel, NamedNode, list[NamedNode], list[NamedNode]]:
    """A task after a scan (two detections), one family of two hypotheses, and a look at truss1
    that saw nothing where the first hypothesis predicts it: that hypothesis is refuted. On the
    embedded store and on an endpoint: the picture's queries run on both."""
    wm = any_wm
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.95, 0.0, 0.0])
    task = wm.start_task(plant, "two hypotheses, one refuted")
    skills = {s.capability: s.iri for s in wm.skills()}
    base = plant_base(plant)
    truss = [NamedNode(f"{base}truss{i}") for i in (1, 2, 3)]
    _, detections = wm.write_execution(task, ExecutionRecord(
        skills["RegionScan"], [ViewpointRecord((0.5, 0.0, 0.6), (0.95, 0.0, 0.6), True)],
        [DetectionRecord((0.87, 0.0, 0.62), 0.03, 7), DetectionRecord((0.87, 0.0, 0.86), 0.03, 8)],
        ["completed"]))
    _, hypotheses = wm.write_family(task, [
        HypothesisRecord({detections[0]: truss[1], detections[1]: truss[2]}),
        HypothesisRecord({detections[0]: truss[0], detections[1]: truss[1]}),
    ], derived_from=detections)
    look, _ = wm.write_execution(task, ExecutionRecord(
        skills["TargetedLook"], [ViewpointRecord((0.6, 0.2, 0.4), (0.95, 0.0, 0.4), True)], [],
        ["nothing_seen", "completed"], hypothesis=hypotheses[0], target=truss[0],
        looked=(0.30, 0.42), empty=[(0.30, 0.42)]))
    wm.refute(hypotheses[0], truss=truss[0], region=NamedNode(f"{look.value}/region/1"),
              execution=look)
    return wm, task, detections, hypotheses


def _svg(wm: WorldModel, task: NamedNode) -> tuple[dict[str, ET.Element], list[str]]:
    root = ET.fromstring(picture.render(picture.world_picture(wm, task), "svg"))
    nodes = {g.findtext(f"{SVG}title") or "": g for g in root.iter(f"{SVG}g")
             if g.get("class") == "node"}
    edges = [g.findtext(f"{SVG}title") or "" for g in root.iter(f"{SVG}g")
             if g.get("class") == "edge"]
    return nodes, edges


def _text(element: ET.Element) -> str:
    return " ".join(t.text or "" for t in element.iter(f"{SVG}text"))


@needs_dot
def test_the_plant_model_is_drawn_with_its_frames_connections_and_ranges(episode) -> None:
    wm, task, _, _ = episode
    nodes, edges = _svg(wm, task)
    for name in ("plantFrame", "stem", "truss1", "truss2", "truss3", "leafDeck", "plant", "base"):
        assert name in nodes, name
    # each connection: a help-vertex from its source to its target, pointing to its frame
    assert "z 0.30–0.45 m" in _text(nodes["truss1OnStem"])
    assert "r 0.04–0.12 m" in _text(nodes["truss1OnStem"])
    assert "z 0.18–0.28 m" in _text(nodes["truss2AboveTruss1"])
    assert {"stem->truss1OnStem", "truss1OnStem->truss1", "truss1OnStem->plantFrame",
            "truss1->truss2AboveTruss1", "truss2AboveTruss1->truss2",
            "base->poseInRobotFrame", "poseInRobotFrame->plantFrame"} <= set(edges)


@needs_dot
def test_hypotheses_associate_detections_and_a_refuted_one_is_dimmed_with_its_region(
        episode) -> None:
    wm, task, _, hypotheses = episode
    nodes, edges = _svg(wm, task)
    refuted, open_ = (re.sub(r"^.*?/family", "family", h.value) for h in hypotheses)
    assert "refuted" in _text(nodes[refuted]) and "open" in _text(nodes[open_])
    # dimmed: grey dashed outline and grey text, where the open one is drawn in colour
    dimmed = nodes[refuted].find(f"{SVG}polygon")
    assert dimmed is not None and dimmed.get("stroke") == "#b0b0b0"
    assert dimmed.get("stroke-dasharray")
    assert {t.get("fill") for t in nodes[refuted].iter(f"{SVG}text")} == {"#9e9e9e"}
    coloured = nodes[open_].find(f"{SVG}polygon")
    assert coloured is not None and coloured.get("stroke") != "#b0b0b0"
    # the region seen empty, and its edge to the hypothesis it refutes
    assert "seen empty at z 0.30–0.42 m" in _text(nodes["execution/2/region/1"])
    assert f"execution/2/region/1->{refuted}" in edges
    assert f"execution/2/region/1->{open_}" not in edges
    # associations: truss -> help-vertex -> detection, the help-vertex tied to its hypothesis
    for hypothesis, truss in ((open_, "truss1"), (refuted, "truss2")):
        vertex = f"{hypothesis}/association/1"
        assert {f"{truss}->{vertex}", f"{vertex}->detection/1", f"{hypothesis}->{vertex}"} \
            <= set(edges), hypothesis


def test_the_dot_source_needs_no_graphviz_program(episode, monkeypatch) -> None:
    wm, task, _, _ = episode
    monkeypatch.setenv("PATH", "")
    source = picture.render(picture.world_picture(wm, task), "dot").decode()
    assert source.startswith("digraph world_model {") and "truss3OnStem" in source
    with pytest.raises(picture.MissingProgramError, match="Graphviz's dot program"):
        picture.render(picture.world_picture(wm, task), "svg")


@pytest.mark.parametrize(("name", "fmt"), [("a.svg", "svg"), ("a.PNG", "png"), ("a.html", "html"),
                                           ("a.dot", "dot")])
def test_the_format_comes_from_the_suffix(name: str, fmt: str, tmp_path) -> None:
    assert picture.picture_format(tmp_path / name) == fmt


def test_an_unknown_suffix_is_refused_naming_the_known_ones(tmp_path) -> None:
    with pytest.raises(InputError, match=r"a\.txt: .*'\.txt'.*\.svg, \.png, \.html, \.dot"):
        picture.picture_format(tmp_path / "a.txt")
