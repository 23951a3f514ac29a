"""The query machine on a fake world: what the rules decide, and what the world model records."""

from __future__ import annotations

from pathlib import Path

import pyoxigraph as ox
import pytest

from reasoner.query_machine import QueryMachine, TaskOutcome
from reasoner.report import task_report
from reasoner.vocabulary import SKILLS_GRAPH
from reasoner.world_model import WorldModel
from tests.reasoner.fake_world import FakeTruss, FakeWorld

EXAMPLES = Path(__file__).parents[2] / "examples"
PAPER = "paper"
"""The planner of these tests: Algorithm 2, a look from all of Skill B's viewpoints at every truss
missing under any hypothesis, which the fake world's ``look_around`` stands for. The fake offers
no look options, so the default (information-gain) planner would know no test but the scan here;
its choices are tested in tests/rules/test_test_selection_lp.py and tests/sim/test_planner.py."""


def _run(wm: WorldModel, world: FakeWorld, model: str = "three_truss"
         ) -> tuple[WorldModel, TaskOutcome]:
    plant = wm.load_plant(model)
    wm.set_plant_pose(plant, [0.95, 0.0])
    task = wm.start_task(plant)
    outcome = QueryMachine(wm, plant, world.executors(),  # type: ignore[arg-type]
                           planner=PAPER).run(task)
    return wm, outcome


def _run_with(wm: WorldModel, world: FakeWorld, **options: float
              ) -> tuple[WorldModel, TaskOutcome]:
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.95, 0.0])
    task = wm.start_task(plant)
    return wm, QueryMachine(wm, plant, world.executors(),  # type: ignore[arg-type]
                            planner=PAPER, **options).run(task)


def _concluded(wm: WorldModel, outcome: TaskOutcome) -> dict[str, float]:
    assert outcome.concluded is not None
    detections = {d.iri: d.position for d in wm.detections(outcome.task)}
    return {t.value.rsplit("/", 1)[-1]: detections[d][2]
            for d, t in wm.associations(outcome.concluded).items()}


def test_all_trusses_visible_concludes_after_skill_a_alone(any_wm: WorldModel) -> None:
    world = FakeWorld([FakeTruss((0.87, 0, 0.36)), FakeTruss((0.87, 0, 0.58)),
                       FakeTruss((0.87, 0, 0.80))])
    wm, outcome = _run(any_wm, world)
    assert outcome.status == "done" and world.calls == ["scan"]
    assert _concluded(wm, outcome) == {"truss1": 0.36, "truss2": 0.58, "truss3": 0.80}


def test_lowest_truss_hidden_is_found_by_skill_b_at_the_predicted_height(any_wm: WorldModel) -> None:
    world = FakeWorld([FakeTruss((0.87, 0, 0.36), hidden_from_front=True),
                       FakeTruss((0.87, 0, 0.58)), FakeTruss((0.87, 0, 0.80))])
    wm, outcome = _run(any_wm, world)
    assert outcome.status == "done" and world.calls == ["scan", "look_around"]
    assert _concluded(wm, outcome) == {"truss1": 0.36, "truss2": 0.58, "truss3": 0.80}
    states = [h.state for h in wm.hypotheses(outcome.task)]
    assert states == ["superseded", "confirmed"]


def test_a_truss_the_look_sees_again_is_a_reobservation_never_matched_nor_reported(
    any_wm: WorldModel,
) -> None:
    # the look for hidden truss3 also sees truss2, which the scan detected: the same truss
    world = FakeWorld([FakeTruss((0.87, 0, 0.36)), FakeTruss((0.87, 0, 0.58)),
                       FakeTruss((0.87, 0, 0.80), hidden_from_front=True)])
    wm, outcome = _run(any_wm, world)
    assert outcome.status == "done"   # matched twice, two hypotheses would differ only in it
    assert _concluded(wm, outcome) == {"truss1": 0.36, "truss2": 0.58, "truss3": 0.80}
    task = outcome.task
    rows = wm.select("select_reobservations", {"task": task}, named_graphs=wm.task_graphs(task))
    (again,) = [(r["detection"], r["earlier"]) for r in rows]
    positions = {d.iri: d.position for d in wm.detections(task, reobservations=True)}
    assert positions[again[0]] == positions[again[1]] == (0.87, 0, 0.58)
    for h in wm.hypotheses(task):   # every family: matched once, as the earlier detection
        assert again[0] not in wm.associations(h.iri) and again[0] not in wm.outliers(h.iri)
    reported = [d["id"] for d in task_report(wm, task)["detections"]]
    assert again[0].value not in reported and again[1].value in reported and len(reported) == 3


def test_unreachable_skill_b_ends_undetermined_not_in_an_exception(any_wm: WorldModel) -> None:
    world = FakeWorld([FakeTruss((0.87, 0, 0.36), hidden_from_front=True),
                       FakeTruss((0.87, 0, 0.58)), FakeTruss((0.87, 0, 0.80))], reachable=False)
    wm, outcome = _run(any_wm, world)
    assert outcome.status == "undetermined" and outcome.concluded is None
    (execution,) = [e for e in wm.executions(outcome.task) if "unreachable_viewpoint" in e.events]
    assert execution.reached == 0
    assert [h.state for h in wm.hypotheses(outcome.task)] == ["open"]


def test_an_extra_truss_beside_the_plant_is_an_outlier_and_the_task_concludes(any_wm: WorldModel) -> None:
    world = FakeWorld([FakeTruss((0.87, 0, 0.36)), FakeTruss((0.87, 0, 0.58)),
                       FakeTruss((0.95, 0.22, 0.68)), FakeTruss((0.87, 0, 0.80))])
    wm, outcome = _run(any_wm, world)
    assert outcome.status == "done"
    assert _concluded(wm, outcome) == {"truss1": 0.36, "truss2": 0.58, "truss3": 0.80}
    assert len(wm.outliers(outcome.concluded)) == 1  # type: ignore[arg-type]


def test_an_empty_look_refutes_a_hypothesis_and_the_provenance_query_says_why(any_wm: WorldModel) -> None:
    # 0.465 and 0.665 fit both (truss1, truss2) and (truss2, truss3); truss3 is hidden
    world = FakeWorld([FakeTruss((0.87, 0, 0.465)), FakeTruss((0.87, 0, 0.665)),
                       FakeTruss((0.87, 0, 0.90), hidden_from_front=True)])
    wm, outcome = _run(any_wm, world)
    assert outcome.status == "done"
    assert _concluded(wm, outcome) == {"truss1": 0.465, "truss2": 0.665, "truss3": 0.90}
    refuted = [h for h in wm.hypotheses(outcome.task) if h.state == "refuted"]
    assert len(refuted) == 1
    text = (EXAMPLES / "why_refuted.rq").read_text()
    graphs = wm.graphs()
    _, rows = wm.run_query(text, {"hypothesis": refuted[0].iri},
                           default_graph=graphs, named_graphs=graphs)
    (row,) = rows
    assert row["truss"].value.endswith("/truss1")
    assert row["skillLabel"].value == "Skill B"
    assert row["plannedFor"] == refuted[0].iri
    assert "decide.lp" in row["rules"].value
    assert float(row["zMax"].value) < 0.465


def test_a_look_whose_upper_viewpoint_is_out_of_reach_refutes_nothing_above_what_it_saw(any_wm: WorldModel) -> None:
    # as above, but the arm reaches no higher than 0.29 m: the look for truss1 under the second
    # hypothesis (predicted at 0.28-0.305 m) covers only its lower part, and the look for truss3
    # reaches no viewpoint at all; neither is evidence against anything it did not see
    world = FakeWorld([FakeTruss((0.87, 0, 0.465)), FakeTruss((0.87, 0, 0.665)),
                       FakeTruss((0.87, 0, 0.90), hidden_from_front=True)], reach_up_to=0.29)
    wm, outcome = _run(any_wm, world)
    assert world.calls == ["scan", "look_around", "look_around"]
    assert outcome.status == "undetermined"
    assert [h.state for h in wm.hypotheses(outcome.task)] == ["open", "open"]
    empty = [(r.z_min, r.z_max) for r in wm.looked_regions(outcome.task) if r.empty]
    assert empty == [pytest.approx((0.28, 0.29))]


def test_an_empty_look_says_empty_only_where_the_camera_covered_it(memory_wm: WorldModel) -> None:
    # plant at z 0: plant-frame and robot-frame heights agree; a look at 0.40-0.50 m
    machine = QueryMachine(memory_wm, "three_truss", {})
    assert machine.seen_empty((0.40, 0.50), None) == []
    assert machine.seen_empty((0.40, 0.50), [(0.20, 0.30)]) == []     # the bands missed it
    assert machine.seen_empty((0.40, 0.50), [(0.20, 0.30), (0.45, 0.70)]) == [
        pytest.approx((0.45, 0.50))]


def test_a_four_truss_plant_runs_with_no_code_change(any_wm: WorldModel) -> None:
    world = FakeWorld([FakeTruss((0.87, 0, 0.30)), FakeTruss((0.87, 0, 0.50)),
                       FakeTruss((0.87, 0, 0.70), hidden_from_front=True),
                       FakeTruss((0.87, 0, 0.90))])
    wm, outcome = _run(any_wm, world, "four_truss")
    assert outcome.status == "done"
    assert _concluded(wm, outcome) == {"truss1": 0.30, "truss2": 0.50, "truss3": 0.70, "truss4": 0.90}


@pytest.mark.parametrize("hidden", [(0,), (1,), (0, 2)])
def test_every_decision_is_recorded_with_its_rules_and_status(any_wm: WorldModel, hidden: tuple[int, ...]) -> None:
    heights = (0.36, 0.58, 0.80)
    world = FakeWorld([FakeTruss((0.87, 0, z), hidden_from_front=i in hidden)
                       for i, z in enumerate(heights)])
    wm, outcome = _run(any_wm, world)
    rows = wm.select("""PREFIX hg: <https://w3id.org/hypograph/core#>
        SELECT ?task ?decision ?status WHERE { GRAPH ?g {
          ?decision a hg:Decision ; hg:partOfTask ?task ; hg:status ?status ; hg:ruleFile "decide.lp" } }""",
                     {"task": outcome.task})
    assert len(rows) == outcome.decisions
    statuses = sorted((int(r["decision"].value.rsplit("/", 1)[-1]), r["status"].value)
                       for r in rows)
    # every decision but the last lets the task run on; the last one records how it ended
    assert [s for _, s in statuses] == ["running"] * (len(statuses) - 1) + ["done"]
    assert outcome.status == "done"


def test_skill_configuration_comes_from_the_plant_model(any_wm: WorldModel) -> None:
    from reasoner.skill_request import look_request, scan_request
    from tests.conftest import DATA

    wm = any_wm
    by_capability = {s.capability: s for s in wm.skills()}
    cases = (("three_truss", 0.30, 1.10, (6, 10)), (DATA / "five_truss.ttl", 0.20, 1.25, None))
    for model, low, high, tomatoes in cases:
        plant = wm.load_plant(model)
        wm.set_plant_pose(plant, [0.95, 0.10])
        scan = scan_request(wm, plant, by_capability["RegionScan"])
        # the ROI runs from the lowest truss of the model to the top of its leaf-removal level
        assert (scan.z_low, scan.z_high) == pytest.approx((low, high))
        assert scan.stem_axis == pytest.approx((0.95, 0.10))
        assert scan.shape.tomatoes == tomatoes   # the five-truss model says nothing of tomatoes
    truss1 = wm.trusses("three_truss")[0]
    look = look_request(wm, "three_truss", by_capability["TargetedLook"], truss1.iri, (0.32, 0.42))
    assert look.target == pytest.approx((0.95, 0.10, 0.37)) and look.looked == (0.32, 0.42)


AMBIGUOUS = [FakeTruss((0.87, 0, 0.465)), FakeTruss((0.87, 0, 0.665)),
             FakeTruss((0.87, 0, 0.90), hidden_from_front=True)]


@pytest.mark.parametrize(
    ("bounds", "incomplete"),
    [({"max_hypotheses": 1}, "hypothesis_bound"), ({"association_timeout": 1e-9}, "time_bound")],
    ids=["hypothesis-bound", "time-bound"],
)
def test_a_family_cut_short_by_a_bound_is_recorded_and_never_concluded_from(
    any_wm: WorldModel, bounds: dict[str, float], incomplete: str
) -> None:
    # the scan fits two matchings: with one hypothesis allowed, or no time to prove the optimum,
    # the family is incomplete, and the look that would have told them apart is not even made
    world = FakeWorld(list(AMBIGUOUS))
    wm = any_wm
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.95, 0.0])
    task = wm.start_task(plant)
    machine = QueryMachine(wm, plant, world.executors(),  # type: ignore[arg-type]
                           max_hypotheses=int(bounds.get("max_hypotheses", 32)), planner=PAPER)
    if "association_timeout" in bounds:   # only the association: the decisions still have time
        machine.associator.solve_timeout = bounds["association_timeout"]
    outcome = machine.run(task)
    assert outcome.status == "undetermined" and outcome.concluded is None
    assert "incomplete" in outcome.reason and world.calls == ["scan"]
    current = wm.current_family(task)
    assert current is not None and current.incomplete == incomplete
    assert wm.conclusion(task) is None
    atoms = [r["atom"].value for r in wm.select(
        """PREFIX hg: <https://w3id.org/hypograph/core#>
        SELECT ?task ?atom WHERE { GRAPH ?g { ?d hg:partOfTask ?task ; hg:derivedAtom ?atom } }""",
        {"task": task})]
    assert f"undetermined(cut_short({incomplete}))" in atoms


def test_a_decision_past_its_time_bound_ends_the_task_undetermined_and_says_so(any_wm: WorldModel) -> None:
    world = FakeWorld(list(AMBIGUOUS))
    wm, outcome = _run_with(any_wm, world, solve_timeout=1e-9)
    assert outcome.status == "undetermined" and world.calls == []
    assert outcome.reason == "rules/decide.lp ran past its time bound of 1e-09 s"
    (status,) = [r["status"].value for r in wm.select(
        """PREFIX hg: <https://w3id.org/hypograph/core#>
        SELECT ?task ?status WHERE { GRAPH ?g { ?d hg:partOfTask ?task ; hg:status ?status } }""",
        {"task": outcome.task})]
    assert status == "undetermined"


def test_the_bounds_come_from_the_world_model_unless_the_caller_sets_them(any_wm: WorldModel) -> None:
    wm = any_wm
    plant = wm.load_plant("three_truss")
    assert (QueryMachine(wm, plant, {}).max_hypotheses, QueryMachine(wm, plant, {}).solve_timeout) \
        == (32, 5.0)
    bounds = ox.NamedNode("https://w3id.org/hypograph/robot/bounds")
    hg = "https://w3id.org/hypograph/core#"
    wm.insert([ox.Quad(bounds, ox.NamedNode("http://www.w3.org/1999/02/22-rdf-syntax-ns#type"),
                       ox.NamedNode(hg + "ReasoningBounds"), SKILLS_GRAPH),
               ox.Quad(bounds, ox.NamedNode(hg + "maxHypotheses"), ox.Literal(4), SKILLS_GRAPH),
               ox.Quad(bounds, ox.NamedNode(hg + "solveTimeout"), ox.Literal(0.5), SKILLS_GRAPH)])
    machine = QueryMachine(wm, plant, {})
    assert (machine.max_hypotheses, machine.solve_timeout) == (4, 0.5)
    assert QueryMachine(wm, plant, {}, max_hypotheses=8).max_hypotheses == 8


def test_a_task_stopped_by_the_decision_bound_is_recorded_undetermined() -> None:
    world = FakeWorld(list(AMBIGUOUS))
    wm = WorldModel()
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.95, 0.0])
    task = wm.start_task(plant)
    outcome = QueryMachine(wm, plant, world.executors(),  # type: ignore[arg-type]
                           max_decisions=2, planner=PAPER).run(task)
    assert outcome.status == "undetermined" and outcome.reason == "the decision bound was reached"
    assert [t.status for t in wm.tasks(task)] == ["undetermined"]
