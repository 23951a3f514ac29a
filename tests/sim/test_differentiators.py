"""What sets the method apart, end to end in the simulator (small images).

Every assertion compares the outcome with the ground truth the scenario sampled for the episode
(:meth:`sim.scenario_spec.Scenario.episode`: where each truss really hangs), never with the
queries that built the report. Each differentiator has a control: the same episode with the
rule that carries it neutralised (its body made false, by ``tools/rule_mutation.py``, on a copy
of ``rules/`` named by ``HYPOGRAPH_RULES``) does not conclude correctly, so the episode really
depends on it.

- every situation of ``sim/scenarios/`` concludes correctly in one episode;
- the radial range rejects the truss of a neighbouring plant (3.1 and 3.3, episode 0);
- negative evidence refutes a hypothesis (``tests/data/refutation.toml``);
- a truss seen again is written as a re-observation, never matched a second time, and left out
  of the report (4, episode 7).

The last two, and their controls, run with the paper's planner (Algorithm 2), whose looks in
those episodes show what they test.
"""

from __future__ import annotations

import json
import math
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import jsonschema
import pytest
from pyoxigraph import NamedNode

from reasoner.planning import DEFAULT_PLANNER
from reasoner.resources import rules_dir
from reasoner.vocabulary import local_name
from reasoner.world_model import WorldModel
from sim.episode import Episode
from sim.report import format_report
from sim.run import run_episode
from sim.scenario import SCENARIO_DIR, load_scenario
from sim.scoring import CORRECT_DISTANCE
from tests.conftest import DATA
from tools.rule_mutation import OFF, mutants_of

WIDTH = 160
REPORT_SCHEMA = json.loads(
    (Path(__file__).resolve().parents[2] / "docs" / "report.schema.json").read_text())
SITUATIONS = sorted(SCENARIO_DIR.glob("*.toml"))
REFUTATION = DATA / "refutation.toml"

Run = Callable[..., tuple[dict[str, Any], Path]]
"""``run(scenario, episode, planner=DEFAULT_PLANNER)``: the episode's report and its store."""


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Run:
    """Run an episode once per module (with the shipped rules), keeping its store."""
    done: dict[tuple[Path, int, str], tuple[dict[str, Any], Path]] = {}

    def once(scenario: Path, episode: int, planner: str = DEFAULT_PLANNER
             ) -> tuple[dict[str, Any], Path]:
        if (scenario, episode, planner) not in done:
            store = tmp_path_factory.mktemp("wm") / "store"
            done[scenario, episode, planner] = (run_episode(
                scenario, episode, width=WIDTH, store=str(store), planner=planner), store)
        return done[scenario, episode, planner]

    return once


@pytest.fixture
def neutralised(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Callable[[str, str], None]:
    """Neutralise, in a copy of the rule folder the reasoner then reads, every rule of a file
    whose head is a given predicate."""
    folder = tmp_path / "rules"
    shutil.copytree(rules_dir(), folder)
    monkeypatch.setenv("HYPOGRAPH_RULES", str(folder))

    def neutralise(file: str, head: str) -> None:
        path = folder / file
        while todo := [m for m in mutants_of(path) if m.mutation == "neutralise"
                       and m.rule.startswith(f"{head}(") and OFF not in m.rule]:
            path.write_text(todo[0].text, encoding="utf-8")
        assert any(m.rule.startswith(f"{head}(") for m in mutants_of(path)), (
            f"no rule of {file} derives {head}")

    return neutralise


def _truth(scenario: Path, episode: int) -> Episode:
    """The episode as the simulator builds it: the ground truth, independent of the reasoning."""
    return load_scenario(scenario).episode(episode)


def _near(position: list[float] | tuple[float, ...], truth: tuple[float, float, float]) -> bool:
    return math.dist(position, truth) <= CORRECT_DISTANCE


def _wrong_conclusion(report: dict[str, Any], truth: Episode) -> list[str]:
    """What is wrong with the report's conclusion against the ground truth (empty if nothing):
    done, every model truss of the episode concluded, each at its real position."""
    if report["status"] != "done" or report["conclusion"] is None:
        return [f"status {report['status']}, no conclusion"]
    concluded = {local_name(t): p for t, p in report["conclusion"]["trusses"].items()}
    real = {t.model: t.center for t in truth.trusses if t.model is not None}
    problems = [f"{name} not concluded" for name in real if name not in concluded]
    problems += [f"{name} concluded at {p}, really at {real.get(name)}"
                 for name, p in concluded.items() if name not in real or not _near(p, real[name])]
    return problems


@pytest.mark.parametrize("scenario", SITUATIONS, ids=[p.stem for p in SITUATIONS])
def test_an_episode_of_every_situation_concludes_where_the_trusses_really_are(
    run: Run, scenario: Path
) -> None:
    report, _ = run(scenario, 0)
    jsonschema.validate(report, REPORT_SCHEMA)
    assert _wrong_conclusion(report, _truth(scenario, 0)) == [], format_report(report)
    assert report["conclusion"]["hypothesis"] in {
        h["id"] for h in report["hypotheses"] if h["state"] == "confirmed"}
    assert report["viewpoints"] == sum(s["viewpoints"] for s in report["skills"])


# --- the radial range ----------------------------------------------------------------------

NEIGHBOUR = [SCENARIO_DIR / "situation_3_1.toml", SCENARIO_DIR / "situation_3_3.toml"]


@pytest.mark.parametrize("scenario", NEIGHBOUR, ids=[p.stem for p in NEIGHBOUR])
def test_the_truss_of_the_neighbouring_plant_is_seen_and_left_out_by_its_distance_from_the_stem(
    run: Run, scenario: Path
) -> None:
    # 3.1: the neighbour's truss hangs within 10 cm in height of one of the plant's; 3.3: anywhere
    report, _ = run(scenario, 0)
    truth = _truth(scenario, 0)
    assert _wrong_conclusion(report, truth) == [], format_report(report)
    (extra,) = [t for t in truth.trusses if t.model is None]
    seen = [d["id"] for d in report["detections"] if _near(d["position"], extra.center)]
    assert seen, "the neighbour's truss is in view: the test needs it detected"
    concluded = next(h for h in report["hypotheses"]
                     if h["id"] == report["conclusion"]["hypothesis"])
    assert not set(seen) & set(concluded["associations"])


@pytest.mark.parametrize("scenario", NEIGHBOUR, ids=[p.stem for p in NEIGHBOUR])
def test_without_the_radial_range_the_same_episode_does_not_conclude_correctly(
    neutralised: Callable[[str, str], None], scenario: Path
) -> None:
    # the control of the test above: spacing and height windows alone do not reject the truss
    neutralised("association.lp", "off_axis")
    report = run_episode(scenario, 0, width=WIDTH)
    assert _wrong_conclusion(report, _truth(scenario, 0)) != [], format_report(report)


# --- refutation by negative evidence ---------------------------------------------------------

def test_a_look_that_sees_nothing_refutes_the_hypothesis_that_predicted_a_truss_there(
    run: Run,
) -> None:
    # Three trusses of a young plant (tests/data/young_top_truss.ttl) fit trusses 1-3 (the top
    # one, above the leaf-removal level, not grown yet) or trusses 2-4 (truss1 missing below).
    # Only a look below the lowest detection tells them apart: it sees nothing.
    report, _ = run(REFUTATION, 0, "paper")
    truth = _truth(REFUTATION, 0)
    assert _wrong_conclusion(report, truth) == [], format_report(report)
    positions = {d["id"]: d["position"] for d in report["detections"]}
    real = {t.model: t.center for t in truth.trusses}
    refuted = [h for h in report["hypotheses"] if h["state"] == "refuted"]
    assert refuted, format_report(report)
    for h in refuted:   # each refuted hypothesis was wrong: one of its trusses is elsewhere
        assert any(local_name(t) not in real or not _near(positions[d], real[local_name(t)])
                   for d, t in h["associations"].items()), h
    (look,) = [s for s in report["skills"] if s.get("hypothesis") in {h["id"] for h in refuted}]
    assert local_name(look["truss"]) == "truss1" and "nothing_seen" in look["events"]
    # and truly, no truss hangs below the lowest detection, where that hypothesis put truss1
    lowest = min(p[2] for p in positions.values())
    assert all(c[2] > lowest - CORRECT_DISTANCE for c in real.values())


def test_without_refutation_the_same_episode_ends_undetermined(
    neutralised: Callable[[str, str], None],
) -> None:
    neutralised("hypotheses.lp", "refuted")
    report = run_episode(REFUTATION, 0, width=WIDTH, planner="paper")
    assert report["status"] == "undetermined" and report["conclusion"] is None, \
        format_report(report)
    assert [h["state"] for h in report["hypotheses"]] == ["open", "open"]


# --- re-observation --------------------------------------------------------------------------

# episode 7 of situation 4: the look for truss3 under one of two hypotheses sees the truss the scan
# detected there again
RESEEN, RESEEN_EPISODE = SCENARIO_DIR / "situation_4.toml", 7


def _reobservations(store: Path, task: NamedNode) -> tuple[dict[str, str], dict[str, Any]]:
    """(re-observation -> the earlier detection it re-observes, every detection's position),
    read back from the stored episode."""
    with WorldModel(path=store) as wm:
        rows = wm.select("select_reobservations", {"task": task},
                         named_graphs=wm.task_graphs(task))
        again = {str(r["detection"].value): str(r["earlier"].value) for r in rows}
        positions = {d.iri.value: d.position
                     for d in wm.detections(task, reobservations=True)}
        matched: set[str] = set()
        for h in wm.hypotheses(task):   # every family, superseded ones too
            matched |= {d.value for d in wm.associations(h.iri)}
            matched |= {d.value for d in wm.outliers(h.iri)}
    return again, {"positions": positions, "matched": matched}


def test_a_truss_seen_again_is_stored_as_a_reobservation_and_neither_matched_nor_reported(
    run: Run,
) -> None:
    report, store = run(RESEEN, RESEEN_EPISODE, "paper")
    truth = _truth(RESEEN, RESEEN_EPISODE)
    assert _wrong_conclusion(report, truth) == [], format_report(report)
    again, stored = _reobservations(store, NamedNode(report["task"]))
    assert again, "the episode has a re-observation: the test needs one"
    positions = stored["positions"]
    for new, earlier in again.items():
        # both are the same real truss: the nearest ground-truth truss, within 6 cm of each
        nearest = min(truth.trusses, key=lambda t: math.dist(positions[new], t.center))
        assert _near(positions[new], nearest.center) and _near(positions[earlier], nearest.center)
        assert new not in stored["matched"] and earlier in stored["matched"]
    reported = [d["id"] for d in report["detections"]]
    assert not set(again) & set(reported) and set(again.values()) <= set(reported)
    # each real truss counts once among the reported detections
    for t in truth.trusses:
        assert sum(_near(d["position"], t.center) for d in report["detections"]) <= 1, t


def test_without_reobservation_the_same_episode_matches_the_truss_twice_and_concludes_wrongly(
    neutralised: Callable[[str, str], None],
) -> None:
    neutralised("reobservation.lp", "reobserves")
    report = run_episode(RESEEN, RESEEN_EPISODE, width=WIDTH, planner="paper")
    assert _wrong_conclusion(report, _truth(RESEEN, RESEEN_EPISODE)) != [], format_report(report)
