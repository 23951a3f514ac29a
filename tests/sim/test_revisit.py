"""Revisit scenarios: parsed with one clear line per mistake, and each visit's plant built from
the one before (the truth follows the plant: lowered, harvested, new)."""

from __future__ import annotations

import datetime as dt
import json
from pathlib import Path

import pytest
from pyoxigraph import NamedNode

from reasoner.cli import main
from reasoner.errors import InputError, ScenarioError, ValidationError
from reasoner.world_model import WorldModel
from reasoner.world_model.instances import Changes, KnownTruss, revision_quads
from sim.revisit import REVISIT_DIR, load_revisit, run_revisit, visits

HEAD = """name = "r"
prior = "three_truss"
episodes = 1
seed = 7
[plant]
position = [0.95, 0.0]
stem_height = 1.4
[[truss]]
model = "truss1"
height = 0.35
[[truss]]
model = "truss2"
height = 0.57
[[truss]]
model = "truss3"
height = 0.79
"""


def _file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "revisit.toml"
    path.write_text(HEAD + text, encoding="utf-8")
    return path


@pytest.mark.parametrize(("text", "message"), [
    pytest.param("", "needs [[visit]] tables", id="no-visit"),
    pytest.param("[[visit]]\nlowered = 0.05\n", "[[visit]] #2: missing key 'days'",
                 id="no-days"),
    pytest.param("[[visit]]\ndays = 0\n", "[[visit]] #2: key 'days' must be positive",
                 id="no-time-between-visits"),
    pytest.param("[[visit]]\ndays = 3\nlowered = [0.08, 0.04]\n",
                 "[[visit]] #2: key 'lowered': range low 0.08 > high 0.04", id="upside-down"),
    pytest.param("[[visit]]\ndays = 3\nharvested = [\"truss9\"]\n",
                 "harvested = 'truss9' names no truss the plant has then", id="unknown-harvest"),
    pytest.param("[[visit]]\ndays = 3\nharvested = [\"truss1\"]\n[[visit]]\ndays = 3\n"
                 "harvested = [\"truss1\"]\n",
                 "[[visit]] #3: harvested = 'truss1' names no truss", id="harvested-twice"),
    pytest.param("[[visit]]\ndays = 3\nnew = [{ above = \"truss3\" }]\n",
                 "[[visit]] #2: new #1: missing key 'spacing'", id="new-without-spacing"),
    pytest.param("[[visit]]\ndays = 3\ncolour = \"red\"\n",
                 "[[visit]] #2: unknown key 'colour'", id="unknown-key"),
    pytest.param("[[visit]]\ndays = 3\n[[visit.leaf]]\noccludes = \"truss4\"\n",
                 "[[visit]] #2 [[visit.leaf]] #1: occludes = 'truss4' names no truss",
                 id="leaf-before-the-new-truss-exists"),
])
def test_a_bad_revisit_scenario_fails_in_one_line_naming_file_and_key(
        tmp_path: Path, text: str, message: str) -> None:
    path = _file(tmp_path, text)
    with pytest.raises(ScenarioError) as error:
        load_revisit(path)
    assert str(path) in str(error.value) and message in str(error.value)
    assert "\n" not in str(error.value)


def test_the_plant_is_lowered_harvested_and_grows_from_visit_to_visit(tmp_path: Path) -> None:
    path = _file(tmp_path, "[[visit]]\ndays = 3\nlowered = 0.05\n"
                           "[[visit]]\ndays = 4\nlowered = 0.04\nharvested = [\"truss1\"]\n"
                           "new = [{ above = \"truss3\", spacing = 0.22 }]\n"
                           "[[visit.leaf]]\noccludes = \"truss4\"\n")
    first, second, third = visits(load_revisit(path))
    heights = [{t.model: round(t.height, 3) for t in v.episode.trusses}
               for v in (first, second, third)]
    assert heights == [{"truss1": 0.35, "truss2": 0.57, "truss3": 0.79},
                       {"truss1": 0.30, "truss2": 0.52, "truss3": 0.74},
                       {"truss2": 0.48, "truss3": 0.70, "truss4": 0.92}]
    # the same tomatoes, moved down with their truss
    before, after = first.episode.truss("truss2"), second.episode.truss("truss2")
    assert [round(b.center[2] - a.center[2], 6) for b, a in
            zip(before.tomatoes, after.tomatoes, strict=True)] == [0.05] * len(before.tomatoes)
    assert (third.harvested, third.new, third.lowered) == (("truss1",), ("truss4",), 0.04)
    assert [leaf.occludes for leaf in third.episode.leaves] == ["truss4"]


def test_the_shipped_revisit_scenarios_parse() -> None:
    shipped = sorted(REVISIT_DIR.glob("*.toml"))
    assert [load_revisit(p).name for p in shipped] == ["R4", "RN", "R3"]
    assert [len(load_revisit(p).visits) + 1 for p in shipped] == [4, 5, 5]


def test_hypograph_revisit_finds_every_change_of_the_shipped_three_truss_plant(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["revisit", "--scenario", str(REVISIT_DIR / "three_truss_revisits.toml"),
                 "--width", "160", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert [v["status"] for v in report["visits"]] == ["done"] * 5
    for visit in report["visits"][1:]:
        found, truth = visit["changes"], visit["truth"]
        assert (found["harvested"], found["new"]) == (truth["harvested"], truth["new"])
        assert found["lowered"] == pytest.approx(truth["lowered"], abs=0.03)
    revisions = [v["changes"]["revision"].rsplit("/", 1)[-1] for v in report["visits"]]
    assert revisions == ["1", "2", "3", "4", "5"]
    # a harvested truss's window, seen clear and empty by the scan, needs no look; a truss
    # behind a leaf (visits 2 and 4) does; at visit 4 (the default, information-gain planner)
    # the look sees truss3 in part, and a look from elsewhere confirms it
    assert [[s for s, _ in v["skills"]] for v in report["visits"]] == [
        ["A", "B"], ["A", "B"], ["A"], ["A", "B", "B"], ["A"]]


def test_a_revisit_refuses_a_plant_that_was_revisited_before(tmp_path: Path) -> None:
    # a store whose plant already has a revision: the run would not start from a first visit
    path = _file(tmp_path, "[[visit]]\ndays = 3\n")
    wm = WorldModel()
    plant = wm.load_plant("three_truss", f"revisit-{path.stem}-0")
    wm.set_plant_pose(plant, [0.95, 0.0])
    first = dt.datetime(2026, 3, 2, tzinfo=dt.UTC)
    wm.insert(revision_quads(
        plant, 1, conclusion=NamedNode("https://x/c"), previous=None, visited=first,
        stem=wm.stem(plant), frame=NamedNode("https://x/f"), changes=Changes(),
        trusses=[KnownTruss(NamedNode("https://x/t"), (0.08, 0.0, 0.35), first)]))
    with pytest.raises(InputError, match="already has 1 instance revision"):
        run_revisit(path, wm=wm)
    assert len(wm.revisions(plant)) == 1


def test_a_revisit_task_that_fails_part_way_is_left_abandoned_with_the_error(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(self: object, task: object) -> None:
        raise RuntimeError("the arm stopped")

    monkeypatch.setattr("reasoner.query_machine.QueryMachine.run", broken)
    wm = WorldModel()
    with pytest.raises(RuntimeError, match="the arm stopped"):
        run_revisit(_file(tmp_path, "[[visit]]\ndays = 3\n"), wm=wm)
    (task,) = wm.tasks()
    assert task.status == "abandoned"
    abandonment = wm.abandonment(task.iri)
    assert abandonment is not None and "RuntimeError: the arm stopped" in abandonment.reason


def test_a_revision_the_model_refuses_is_reported_and_the_next_visit_goes_on(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(self: object, plant: str, *args: object) -> None:
        raise ValidationError(f"revision of plant {plant!r} refused: a truss left its window")

    monkeypatch.setattr("reasoner.world_model.instances.Instances._check", refuse)
    wm = WorldModel()
    report = run_revisit(_file(tmp_path, "[[visit]]\ndays = 3\n"), wm=wm, width=160)
    assert [v["status"] for v in report["visits"]] == ["done", "done"]
    assert [v["changes"]["revision"] for v in report["visits"]] == [None, None]
    assert all(v["changes"]["reason"].endswith("refused: a truss left its window")
               for v in report["visits"])
    assert wm.revisions(report["plant"]) == []
