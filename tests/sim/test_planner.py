"""The information-gain planner end to end: same episode, both planners, scored against the
sampled ground truth; what the planner chose is recorded in the world model."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest
from pyoxigraph import NamedNode

from reasoner.cli import build_parser, main
from reasoner.query_machine import QueryMachine
from reasoner.resources import rules_dir
from reasoner.world_model import WorldModel, open_world_model
from sim.run import run_episode
from sim.scenario import find_scenario, load_scenario
from tools.rule_mutation import OFF, mutants_of

WIDTH = 320
TWO_MATCHINGS = ("situation_3_2", 5)
"""An episode whose scan leaves two complete matchings: the neighbour's truss, inside the radial
range as the front view measures it, could be truss 1."""


def _localised(report: dict, scenario: str, episode: int) -> bool:
    """Every truss of the sampled episode has a concluded position within 6 cm of it."""
    truth = load_scenario(find_scenario(scenario)).episode(episode).ground_truth()
    concluded = report["conclusion"]["trusses"] if report["conclusion"] else {}
    by_name = {iri.rsplit("/", 1)[-1]: p for iri, p in concluded.items()}
    return all(name in by_name and math.dist(by_name[name], position) <= 0.06
               for name, position in truth if name is not None)


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[dict, str]]:
    out = {}
    for planner in ("paper", "infogain"):
        store = str(tmp_path_factory.mktemp(planner) / "wm")
        out[planner] = (run_episode("situation_2_1", 0, width=WIDTH, store=store,
                                    planner=planner), store)
    return out


def test_both_planners_localise_every_truss(runs: dict[str, tuple[dict, str]]) -> None:
    for report, _ in runs.values():
        assert report["status"] == "done"
        assert _localised(report, "situation_2_1", 0)


def test_infogain_needs_fewer_viewpoints_and_less_travel(runs: dict[str, tuple[dict, str]]) -> None:
    paper, infogain = runs["paper"][0], runs["infogain"][0]
    assert infogain["viewpoints"] < paper["viewpoints"]
    assert infogain["camera_travel"] < paper["camera_travel"]
    assert infogain["cost"] < paper["cost"]
    # the knowledge-driven scan covers the model's truss windows only
    assert infogain["skills"][0]["viewpoints"] < paper["skills"][0]["viewpoints"]


def test_the_planner_and_its_choice_are_in_the_world_model(
        runs: dict[str, tuple[dict, str]]) -> None:
    for planner, (report, store) in runs.items():
        assert report["planner"] == planner
        with open_world_model(store=store) as wm:
            assert wm.tasks()[-1].planner == planner
            _, rows = wm.run_query(_DECISION_ATOMS)
            atoms = {str(r["atom"].value) for r in rows}
        chosen = {a for a in atoms if a.startswith("views(")}
        # only the information-gain planner narrows a look to some of its viewpoints
        assert bool(chosen) == (planner == "infogain"), chosen


_DECISION_ATOMS = """
PREFIX hg: <https://w3id.org/hypograph/core#>
SELECT ?atom WHERE { GRAPH ?g { ?d a hg:Decision ; hg:derivedAtom ?atom } }
"""


def test_the_default_planner_is_the_information_gain_one(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # measured better (the README's comparison): every command that chooses one planner
    # defaults to it, and a run without --planner records it in its report and its task
    store = str(tmp_path / "wm")
    assert main(["run", "--width", "160", "--json", "--store", store]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["planner"] == "infogain"
    with open_world_model(store=store) as wm:
        _, rows = wm.run_query(_TASK_PLANNER, named_graphs=wm.graphs())
    assert [(r["task"].value, r["planner"].value) for r in rows] == [(report["task"], "infogain")]
    commands = [["run"], ["revisit", "--scenario", "r.toml"], ["row", "--scenario", "r.toml"],
                ["experiment"]]
    assert [build_parser().parse_args(c).planner for c in commands] == ["infogain"] * 4


_TASK_PLANNER = """
PREFIX hg: <https://w3id.org/hypograph/core#>
SELECT ?task ?planner WHERE { GRAPH ?g { ?task hg:planner ?planner } }
"""


def test_an_unknown_planner_is_refused() -> None:
    from reasoner.errors import InputError
    from reasoner.query_machine import QueryMachine

    with pytest.raises(InputError, match="planner 'greedy'"):
        QueryMachine(WorldModel(), "three_truss", {}, planner="greedy")


def test_two_complete_matchings_are_told_apart_by_measuring_the_disputed_cluster_again(
        tmp_path: Path) -> None:
    store = str(tmp_path / "wm")
    report = run_episode(*TWO_MATCHINGS, width=WIDTH, planner="infogain", store=store)
    assert report["status"] == "done" and _localised(report, *TWO_MATCHINGS), report["evaluation"]
    looks = [s for s in report["skills"] if s["skill"] == "B"]
    assert len(looks) == 1 and looks[0]["viewpoints"] == 1
    # the rules are told which detection the look was aimed at (so that it is not aimed again)
    with open_world_model(store=store) as wm:
        task = NamedNode(report["task"])
        aimed = [(r.confirms.value, r.execution.value) for r in wm.looked_regions(task)
                 if r.confirms is not None]
        machine = QueryMachine(wm, report["plant"], {}, planner="infogain")
        facts = {str(f) for f in machine.decision_facts(task)}
    assert aimed and all(f'aimed_at("{d}","{e}")' in facts for d, e in aimed), aimed


def test_without_disputed_detections_the_same_episode_ends_undetermined(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    folder = tmp_path / "rules"
    shutil.copytree(rules_dir(), folder)
    monkeypatch.setenv("HYPOGRAPH_RULES", str(folder))
    path = folder / "quality.lp"
    while todo := [m for m in mutants_of(path) if m.mutation == "neutralise"
                   and m.rule.startswith("disputed(") and OFF not in m.rule]:
        path.write_text(todo[0].text, encoding="utf-8")
    report = run_episode(*TWO_MATCHINGS, width=WIDTH, planner="infogain")
    assert report["status"] == "undetermined"


@pytest.mark.parametrize(
    ("scenario", "episode", "planner"),
    [("situation_2_1", 5, "infogain"), ("situation_3_3", 18, "infogain"),
     ("situation_5_1", 12, "paper"), ("situation_4", 19, "infogain")],
    ids=["stacked-trusses-cut-by-counts", "other-truss-tomatoes-known", "outlier-is-no-other-truss",
         "known-tomatoes-cut-with-the-rest"])
def test_each_truss_is_measured_from_its_own_tomatoes(
    scenario: str, episode: int, planner: str,
) -> None:
    # 2.1 episode 5: the scan's merged cluster of trusses 2 and 3 was cut 5 / 13 (average
    # linkage), and the look at truss 3 then saw part of truss 2 with it (8.7 cm off); cut by
    # the model's counts it is 10 / 8. 3.3 episode 18: the look from one side at the leaf-hidden
    # truss 2 saw truss 3's lowest tomatoes with it (7 cm off); those the scan saw on truss 3,
    # which the look's hypothesis matches, are truss 3's now. 5.1 episode 12: a look at truss 2
    # sees again 3 of its tomatoes that an earlier look found below its range; the hypothesis
    # leaves that cluster out, so they are no other truss's and still count. 4 episode 19: the
    # look at truss 2 sees 3 tomatoes of truss 1 (a cluster the matching leaves out) and 3 of
    # truss 3 with it; truss 3's left out before clustering, the other 11 stayed one cluster
    # (5.5 cm off); clustered with them, the 14 are cut, and truss 3's left out after
    report = run_episode(scenario, episode, width=WIDTH, planner=planner)
    assert report["status"] == "done"
    assert _localised(report, scenario, episode)
