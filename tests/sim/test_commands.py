"""The simulator's jobs as commands (``hypograph run``, ``sim``, ``experiment
--design-time-perception``), and every example query of ``examples/`` on a stored episode.

Outcomes are checked against the ground truth the scenario samples for the episode (where each
truss really hangs), not against the output's own ground-truth section.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
from pathlib import Path
from typing import Any

import pytest

from reasoner.cli import main
from sim.episode import Episode
from sim.scenario import SCENARIO_DIR, load_scenario
from sim.scoring import CORRECT_DISTANCE
from tests.conftest import DATA

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.rq"))
WIDTH = "160"
REFUTATION = DATA / "refutation.toml"   # three trusses that fit two matchings; a look refutes one


def _truth(scenario: Path, episode: int = 0) -> Episode:
    return load_scenario(scenario).episode(episode)


def _near(a: list[float] | tuple[float, ...], b: tuple[float, float, float]) -> bool:
    return math.dist(a, b) <= CORRECT_DISTANCE


def test_run_prints_the_report_and_its_progress_for_the_default_situation(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["run", "--width", WIDTH]) == 0
    captured = capsys.readouterr()
    out = captured.out
    assert out.startswith("scenario 2.1, episode 0 (seed 210), plant three_truss\n")
    progress = captured.err.splitlines()
    assert progress[0].startswith("… Skill A: ") and progress[-1].startswith("… done: concluded ")
    # "conclusion: family/2/hypothesis/1: truss1 at z 0.386, truss2 at z 0.623, truss3 at z 0.863"
    (line,) = [x for x in out.splitlines() if x.startswith("conclusion: ")]
    concluded = {name: float(z) for name, z in re.findall(r"(truss\d+) at z ([\d.]+)", line)}
    real = {t.model: t.center[2] for t in _truth(SCENARIO_DIR / "situation_2_1.toml").trusses}
    assert concluded.keys() == real.keys()
    assert all(abs(concluded[t] - real[t]) <= CORRECT_DISTANCE for t in real), (concluded, real)


def _sim(capsys: pytest.CaptureFixture[str], *args: str) -> dict[str, Any]:
    assert main(["sim", "--scenario", str(SCENARIO_DIR / "situation_2_1.toml"), "--json",
                 "--width", WIDTH, *args]) == 0
    out: dict[str, Any] = json.loads(capsys.readouterr().out)
    return out


def test_sim_skill_a_detects_the_trusses_no_leaf_hides(capsys: pytest.CaptureFixture[str]) -> None:
    out = _sim(capsys, "--skill", "A")
    truth = _truth(SCENARIO_DIR / "situation_2_1.toml")
    hidden = {leaf.occludes for leaf in truth.leaves}
    assert hidden == {"truss1"}
    detected = {t.model for t in truth.trusses
                if any(_near(d["position"], t.center) for d in out["detections"])}
    assert detected == {"truss2", "truss3"}
    assert out["skill"] == "A" and "completed" in out["events"]


def test_sim_skill_b_finds_the_hidden_truss_from_the_side(capsys: pytest.CaptureFixture[str]) -> None:
    out = _sim(capsys, "--skill", "B", "--truss", "truss1")
    truss1 = _truth(SCENARIO_DIR / "situation_2_1.toml").truss("truss1")
    assert "found" in out["events"]
    assert any(_near(d["position"], truss1.center) for d in out["detections"])
    assert any(v["reached"] for v in out["viewpoints"])


def test_design_time_perception_leaves_two_trusses_merged_in_one_cluster(tmp_path: Path) -> None:
    # 3.1 episode 0: the neighbour's truss hangs beside truss3; the perception configured from
    # the model splits the merged cluster, the design-time (paper's) perception does not
    most = max(len(t.tomatoes) for t in _truth(SCENARIO_DIR / "situation_3_1.toml").trusses)
    counts = {}
    for flag in ([], ["--design-time-perception"]):
        out = tmp_path / ("design" if flag else "default")
        assert main(["experiment", "--situations", "3.1", "--episodes", "1", "--jobs", "1",
                     "--width", WIDTH, "--out", str(out), *flag]) == 0
        (episode,) = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
        counts[bool(flag)] = max(d["tomatoes"] for d in episode["detections"])
    assert counts[False] <= most < counts[True], (counts, most)


# --- the example queries, on a stored episode ------------------------------------------------

@pytest.fixture(scope="module")
def stored(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], str]:
    """The refutation episode, run as a command with ``--store``: (its report, the store).
    With the paper's planner, one look (from all of Skill B's viewpoints) refutes."""
    store = str(tmp_path_factory.mktemp("examples") / "wm")
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["run", "--scenario", str(REFUTATION), "--store", store, "--width", WIDTH,
                     "--json", "--planner", "paper"]) == 0
    return json.loads(out.getvalue()), store


def _rows(capsys: pytest.CaptureFixture[str], example: str, store: str, *args: str
          ) -> list[dict[str, str]]:
    """The rows of an example query on the store, each variable's value as text."""
    assert main(["query", str(ROOT / "examples" / f"{example}.rq"), "--store", store,
                 "--format", "json", *args]) == 0
    bindings = json.loads(capsys.readouterr().out)["results"]["bindings"]
    return [{k: v["value"] for k, v in row.items()} for row in bindings]


def _hypotheses(report: dict[str, Any]) -> tuple[str, str]:
    """(the confirmed hypothesis, the refuted one) of the refutation episode."""
    state = {h["state"]: h["id"] for h in report["hypotheses"]}
    return state["confirmed"], state["refuted"]


def _select_trusses(report: dict[str, Any], store: str, capsys: pytest.CaptureFixture[str]) -> None:
    rows = _rows(capsys, "select_trusses", store, "--plant", report["plant"])
    assert [(r["truss"].rsplit("/", 1)[-1], int(r["rank"])) for r in rows] == [
        (f"truss{i}", i) for i in range(1, 5)]
    truth = _truth(REFUTATION)
    for r in rows:   # each real truss hangs inside its model window
        name = r["truss"].rsplit("/", 1)[-1]
        if name != "truss4":   # not grown yet
            assert float(r["zMin"]) <= truth.truss(name).height <= float(r["zMax"])


def _detected_under_hypothesis(report: dict[str, Any], store: str,
                               capsys: pytest.CaptureFixture[str]) -> None:
    confirmed, refuted = _hypotheses(report)
    rows = _rows(capsys, "detected_under_hypothesis", store)
    truth = _truth(REFUTATION)
    under = {h: {r["truss"].rsplit("/", 1)[-1]: (float(r["x"]), float(r["y"]), float(r["z"]))
                 for r in rows if r["hypothesis"] == h} for h in (confirmed, refuted)}
    assert under[confirmed].keys() == {"truss1", "truss2", "truss3"}
    assert all(_near(p, truth.truss(t).center) for t, p in under[confirmed].items())
    # the refuted one took the same detections one truss up: none where it says
    assert under[refuted].keys() == {"truss2", "truss3", "truss4"}
    assert not any(_near(p, truth.truss(t).center) for t, p in under[refuted].items()
                   if t != "truss4")


def _where_should_truss_be(report: dict[str, Any], store: str,
                           capsys: pytest.CaptureFixture[str]) -> None:
    confirmed, refuted = _hypotheses(report)
    rows = _rows(capsys, "where_should_truss_be", store, "--plant", report["plant"])
    predicted = {(r["hypothesis"], r["truss"].rsplit("/", 1)[-1]):
                 (float(r["x"]), float(r["y"]), float(r["zLow"]), float(r["zHigh"])) for r in rows}
    assert predicted.keys() == {(confirmed, "truss4"), (refuted, "truss1")}
    truth = _truth(REFUTATION)
    x, y, low, high = predicted[refuted, "truss1"]
    assert (x, y) == pytest.approx(truth.stem_position)     # on the stem, in the robot frame
    assert high < truth.truss("truss1").height               # truss1 really hangs above it
    x, y, low, high = predicted[confirmed, "truss4"]
    assert low > truth.truss("truss3").height


def _why_refuted(report: dict[str, Any], store: str, capsys: pytest.CaptureFixture[str]) -> None:
    confirmed, refuted = _hypotheses(report)
    (row,) = _rows(capsys, "why_refuted", store)
    look = next(s for s in report["skills"] if s.get("hypothesis") == refuted)
    assert (row["hypothesis"], row["plannedFor"], row["execution"]) == (
        refuted, refuted, look["execution"])
    assert row["truss"].endswith("/truss1") and row["skillLabel"] == "Skill B"
    assert "decide.lp" in row["rules"].split()
    # the region it saw empty is really empty: no truss hangs there
    low, high = float(row["zMin"]), float(row["zMax"])
    assert not any(low <= t.center[2] <= high for t in _truth(REFUTATION).trusses)
    # --bind picks one hypothesis: the confirmed one has no refutation
    assert _rows(capsys, "why_refuted", store, "--bind", f"hypothesis={confirmed}") == []
    assert len(_rows(capsys, "why_refuted", store, "--bind", f"hypothesis={refuted}")) == 1


def _alternatives(report: dict[str, Any], store: str, capsys: pytest.CaptureFixture[str]) -> None:
    confirmed, refuted = _hypotheses(report)
    pairs = {(r["hypothesis"], r["alternative"]) for r in _rows(capsys, "alternatives", store)}
    assert pairs == {(confirmed, refuted), (refuted, confirmed)}
    bound = _rows(capsys, "alternatives", store, "--bind", f"hypothesis={refuted}")
    assert [(r["hypothesis"], r["alternative"]) for r in bound] == [(refuted, confirmed)]


CHECKS = {f.__name__.lstrip("_"): f for f in (
    _select_trusses, _detected_under_hypothesis, _where_should_truss_be, _why_refuted,
    _alternatives)}


def test_every_example_query_has_a_check() -> None:
    assert sorted(CHECKS) == [p.stem for p in EXAMPLES]


@pytest.mark.parametrize("example", [p.stem for p in EXAMPLES])
def test_an_example_query_answers_its_question_on_a_stored_episode(
    stored: tuple[dict[str, Any], str], capsys: pytest.CaptureFixture[str], example: str
) -> None:
    report, store = stored
    CHECKS[example](report, store, capsys)
