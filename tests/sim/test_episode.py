"""Whole episodes in the simulator (small images): status, report schema, determinism."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest
from pyoxigraph import NamedNode

import reasoner.errors
import sim.run
from reasoner.cli import main
from reasoner.vocabulary import GROUND_TRUTH_GRAPH
from reasoner.world_model import WorldModel
from sim.run import run_episode
from sim.scenario import SCENARIO_DIR
from skills.errors import SkillError
from tests.conftest import DATA

ROOT = Path(__file__).resolve().parents[2]

WIDTH = 160
REPORT_SCHEMA: dict[str, Any] = json.loads((ROOT / "docs" / "report.schema.json").read_text())
"""The report of run --json (extra keys are allowed): the one copy, documented in docs/report.md."""


def _run(name: str, episode: int = 0, **kw: Any) -> dict[str, Any]:
    return run_episode(SCENARIO_DIR / f"situation_{name}.toml", episode, width=WIDTH, **kw)


def test_hidden_lowest_truss_is_noticed_and_found_by_skill_b() -> None:
    report = _run("2_1")
    assert [s["skill"] for s in report["skills"]] == ["A", "B"]
    assert report["skills"][1]["truss"].endswith("/truss1")
    assert "found" in report["skills"][1]["events"]
    assert report["after_skill_a"]["recall"] < 1.0 <= report["evaluation"]["recall"]
    assert len(report["conclusion"]["trusses"]) == 3


def test_a_four_truss_plant_concludes_four_trusses_with_no_code_change() -> None:
    report = _run("4")
    assert report["plant"] == "four_truss"
    assert sorted(t.rsplit("/", 1)[-1] for t in report["conclusion"]["trusses"]) == [
        "truss1", "truss2", "truss3", "truss4"]


def test_skill_b_out_of_reach_ends_undetermined_not_in_an_exception() -> None:
    report = run_episode(DATA / "skill_b_out_of_reach.toml", width=WIDTH)
    jsonschema.validate(report, REPORT_SCHEMA)
    assert report["status"] == "undetermined" and report["conclusion"] is None
    assert "unreachable_viewpoint" in report["skills"][-1]["events"]
    assert report["evaluation"]["outcome"] == "undetermined"


def _stable(report: dict[str, Any]) -> dict[str, Any]:
    task = report["task"]
    text = repr({k: v for k, v in report.items() if k not in ("task", "seconds")})
    return {"text": text.replace(task, "TASK")}


def test_the_same_seed_gives_the_same_episode() -> None:
    assert _stable(_run("2_1", seed=7)) == _stable(_run("2_1", seed=7))


def test_with_a_store_the_episode_stays_queryable(tmp_path: Any) -> None:
    store = tmp_path / "wm"
    report = _run("2_1", store=str(store))
    with WorldModel(path=store) as wm:
        assert [d.iri.value for d in wm.detections(NamedNode(report["task"]))] == [
            d["id"] for d in report["detections"]]
        concluded = wm.conclusion(NamedNode(report["task"]))
        assert concluded is not None and concluded[0].value == report["conclusion"]["hypothesis"]
        assert wm.has_graph(GROUND_TRUTH_GRAPH)


def test_two_plants_share_one_endpoint_and_their_episodes_stay_apart(oxigraph_server: str) -> None:
    first = _run("2_1", endpoint=oxigraph_server, plant="row1-plant1")
    second = _run("1", endpoint=oxigraph_server, plant="row1-plant2")
    assert first["status"] == second["status"] == "done"
    with WorldModel(endpoint=oxigraph_server) as wm:
        assert {"row1-plant1", "row1-plant2"} <= set(wm.plants())
        for report in (first, second):
            task = NamedNode(report["task"])
            assert [d.iri.value for d in wm.detections(task)] == [d["id"] for d in report["detections"]]
            concluded = wm.conclusion(task)
            assert concluded is not None and concluded[0].value == report["conclusion"]["hypothesis"]


def test_a_failing_skill_is_one_line_on_the_command_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # The skills raise their own error (they import nothing of the reasoner); the CLI prints it
    # like every other user-facing error.
    def failing(args: Any) -> int:
        raise SkillError("the rig failed to capture an image: camera unplugged")

    monkeypatch.setattr(sim.run, "cmd_run", failing)
    assert main(["run"]) == 1
    assert capsys.readouterr().err == (
        "hypograph: error: the rig failed to capture an image: camera unplugged\n")
    assert SkillError is reasoner.errors.SkillError


def test_the_report_of_a_stored_episode_is_rebuilt_from_the_world_model_alone(
    tmp_path: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    # two episodes on one plant of one store: 2.3 episode 14 refutes a hypothesis on the way
    # (with the paper's planner), 2.1 episode 0 runs with the default one, and each task keeps
    # its own ground truth and planner
    store = str(tmp_path / "wm")
    runs = []
    for scenario, episode, *planner in (("situation_2_3", "14", "--planner", "paper"),
                                        ("situation_2_1", "0")):
        assert main(["run", "--scenario", scenario, "--episode", episode, "--store", store,
                     "--width", str(WIDTH), "--json", *planner]) == 0
        report = json.loads(capsys.readouterr().out)
        del report["seconds"]
        runs.append(report)
    assert [h["state"] for h in runs[0]["hypotheses"]] == ["refuted", "confirmed"]
    assert all(h["associations"] for h in runs[0]["hypotheses"])
    for report in runs:
        assert main(["report", "--store", store, "--task", report["task"], "--json"]) == 0
        assert json.loads(capsys.readouterr().out) == report
    assert main(["report", "--store", store]) == 0   # the newest task, as a person reads it
    assert capsys.readouterr().out.startswith("scenario 2.1, episode 0 (seed 210)")
