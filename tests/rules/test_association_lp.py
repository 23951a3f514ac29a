"""association.lp: every optimal matching of the detections to the model trusses, as a set."""

from __future__ import annotations

import random
import subprocess
import sys
from pathlib import Path

import pytest
from clingo import Function
from rule_cases import answer, answers, case_text, run

from reasoner.resources import rule_file
from reasoner.rule_engine import Value, atoms, fact, parse_facts, solve

ONE_TRUSS_40_140 = (
    "truss(t1, 1). abs_range(t1, 300, 450). radial_range(t1, 40, 140). tolerance(20). "
)
SPACED_ONLY = (   # absolute ranges too wide to matter: only the spacings constrain
    "truss(t1, 1). truss(t2, 2). truss(t3, 3). abs_range(t1, 0, 2000). abs_range(t2, 0, 2000). "
    "abs_range(t3, 0, 2000). spacing(t1, t2, 180, 280). spacing(t2, t3, 180, 280). "
    "tolerance(20). "
)

# (plant, facts, expected optimal answer sets over assign/2 and outlier/1)
CASES = [
    pytest.param(
        "three_truss_wide",
        "detection(d1, 560, 80). detection(d2, 760, 80).",
        {
            answer("assign(d1,truss1) assign(d2,truss2)"),
            answer("assign(d1,truss2) assign(d2,truss3)"),
        },
        id="two-detections-200mm-apart-without-absolute-constraint-give-two-hypotheses",
    ),
    pytest.param(
        "three_truss",
        "detection(d1, 600, 80). detection(d2, 830, 80).",
        {answer("assign(d1,truss2) assign(d2,truss3)")},
        id="absolute-ranges-leave-one-hypothesis-for-600-and-830",
    ),
    pytest.param(
        "three_truss",
        "detection(d1, 465, 80). detection(d2, 665, 80).",
        {
            answer("assign(d1,truss1) assign(d2,truss2)"),
            answer("assign(d1,truss2) assign(d2,truss3)"),
        },
        id="detections-where-absolute-ranges-overlap-give-two-hypotheses",
    ),
    pytest.param(
        "three_truss",
        "detection(d1, 375, 80). detection(d2, 500, 80). detection(d3, 605, 80). "
        "detection(d4, 835, 80).",
        {answer("assign(d1,truss1) assign(d3,truss2) assign(d4,truss3) outlier(d2)")},
        id="extra-detection-between-two-trusses-is-an-outlier",
    ),
    pytest.param(
        "three_truss",
        "detection(d1, 375, 80). detection(d2, 605, 220). detection(d3, 835, 80).",
        {answer("assign(d1,truss1) assign(d3,truss3) outlier(d2)")},
        id="detection-220mm-from-the-stem-axis-is-an-outlier",
    ),
    pytest.param(
        "three_truss",
        "detection(d1, 420, 80). tomatoes(d1, 16). "
        "detection(d2, 625, 80). tomatoes(d2, 8). detection(d3, 890, 80). tomatoes(d3, 12).",
        # a truss of the model carries 6-10 tomatoes: 16 are two trusses merged into one
        # cluster; 12 is within the tomato tolerance (2, a tomato tracked twice)
        {answer("assign(d2,truss2) assign(d3,truss3) outlier(d1)")},
        id="cluster-with-more-tomatoes-than-a-truss-carries-is-an-outlier",
    ),
    pytest.param(
        "three_truss",
        "detection(d1, 600, 80). detection(d2, 650, 80).",
        {
            answer("assign(d1,truss2) outlier(d2)"),
            answer("assign(d2,truss2) outlier(d1)"),
            answer("assign(d2,truss3) outlier(d1)"),
        },
        id="detections-50mm-apart-cannot-both-be-trusses",
    ),
    pytest.param(
        "three_truss_wide",
        "detection(d1, 560, 80). detection(d2, 760, 80). empty(look1, 250, 420).",
        {answer("assign(d1,truss1) assign(d2,truss2)")},
        # truss1 would be at 260-400 if d1 were truss2: that is where look1 saw nothing.
        id="observed-empty-region-removes-hypothesis-that-predicts-a-missing-truss-there",
    ),
    pytest.param(
        "three_truss_wide",
        "detection(d1, 560, 80). detection(d2, 760, 80). empty(look1, 300, 420).",
        {
            answer("assign(d1,truss1) assign(d2,truss2)"),
            answer("assign(d1,truss2) assign(d2,truss3)"),
        },
        id="empty-region-covering-part-of-the-prediction-removes-nothing",
    ),
    pytest.param(
        "four_truss",
        "detection(d1, 320, 80). detection(d2, 520, 80). detection(d3, 720, 80). "
        "detection(d4, 920, 80).",
        {answer("assign(d1,truss1) assign(d2,truss2) assign(d3,truss3) assign(d4,truss4)")},
        id="four-truss-plant-all-seen",
    ),
    pytest.param(
        "four_truss",
        "detection(d1, 600, 80). detection(d2, 800, 80).",
        {   # 600 is in the windows of truss2 (410-620) and truss3 (570-850), 800 in truss3's
            # and truss4's (730-1080), 200 apart: one spacing (160-240)
            answer("assign(d1,truss2) assign(d2,truss3)"),
            answer("assign(d1,truss3) assign(d2,truss4)"),
        },
        id="four-truss-plant-two-seen-gives-two-hypotheses",
    ),
    pytest.param(
        "three_truss",
        "",
        {answer("")},
        id="no-detections-give-one-matching-with-every-truss-missing",
    ),
    pytest.param(
        "iri_plant",
        'detection("https://example.org/d1", 375, 80). detection("https://example.org/d2", 605, 80).',
        {
            answer(
                'assign("https://example.org/d1","https://example.org/plant1#truss1") '
                'assign("https://example.org/d2","https://example.org/plant1#truss2")'
            )
        },
        id="iri-identifiers-work-like-constants",
    ),
    pytest.param(
        None,
        "truss(t1, 1). truss(t2, 2). abs_range(t1, 300, 800). abs_range(t2, 300, 800). "
        "detection(d1, 400, 0). detection(d2, 600, 0).",
        {answer("assign(d1,t1) assign(d2,t2)")},
        id="without-spacings-the-order-along-the-stem-still-holds",
    ),
    pytest.param(
        None,
        "truss(t1, 1). truss(t2, 2). abs_range(t1, 300, 320). abs_range(t2, 400, 1000). "
        "spacing(t1, t2, 180, 200). detection(d1, 700, 0).",
        {answer("outlier(d1)")},
        # As t2, d1 would put t1 at 500-520, outside t1's own range: no room for t1.
        id="detection-leaving-no-room-for-a-missing-truss-is-an-outlier",
    ),
    pytest.param(
        None,
        "truss(t1, 1). abs_range(t1, 300, 450). detection(d1, 465, 0).",
        {answer("outlier(d1)")},
        id="without-tolerance-15mm-above-the-range-is-outside",
    ),
    pytest.param(
        None,
        "truss(t1, 1). abs_range(t1, 300, 450). detection(d1, 465, 0). tolerance(20).",
        {answer("assign(d1,t1)")},
        id="tolerance-widens-the-range",
    ),
    # The distance from the stem axis: radial_range 40-140 widened by the tolerance to 20-160.
    pytest.param(None, ONE_TRUSS_40_140 + "detection(d1, 400, 19).", {answer("outlier(d1)")},
                 id="closer-to-the-stem-axis-than-the-radial-range-is-no-truss"),
    pytest.param(None, ONE_TRUSS_40_140 + "detection(d1, 400, 25).", {answer("assign(d1,t1)")},
                 id="tolerance-widens-the-radial-range-towards-the-stem"),
    pytest.param(None, ONE_TRUSS_40_140 + "detection(d1, 400, 155).", {answer("assign(d1,t1)")},
                 id="tolerance-widens-the-radial-range-away-from-the-stem"),
    # The spacing between neighbours, 180-280, gets twice the tolerance between two measured
    # heights: 140-320.
    pytest.param(
        None,
        SPACED_ONLY + "detection(d1, 500, 0). detection(d2, 900, 0).",
        {answer("assign(d1,t1) assign(d2,t3)")},
        id="detections-400mm-apart-are-too-far-for-neighbours-and-skip-one-truss",
    ),
    pytest.param(
        None,
        SPACED_ONLY + "detection(d1, 500, 0). detection(d2, 650, 0).",
        {answer("assign(d1,t1) assign(d2,t2)"), answer("assign(d1,t2) assign(d2,t3)")},
        id="tolerance-lets-neighbours-hang-closer-than-the-spacing",
    ),
    pytest.param(
        None,
        SPACED_ONLY + "detection(d1, 500, 0). detection(d2, 810, 0).",
        {answer("assign(d1,t1) assign(d2,t2)"), answer("assign(d1,t2) assign(d2,t3)")},
        id="tolerance-lets-neighbours-hang-farther-apart-than-the-spacing",
    ),
    pytest.param(
        None,
        SPACED_ONLY + "detection(d1, 500, 0). detection(d2, 640, 0).",
        {answer("assign(d1,t1) assign(d2,t2)"), answer("assign(d1,t2) assign(d2,t3)")},
        id="neighbours-exactly-at-the-lower-bound-fit",
    ),
    pytest.param(
        None,
        SPACED_ONLY + "detection(d1, 500, 0). detection(d2, 639, 0).",
        {answer(f"assign({d},{t}) outlier({o})") for d, o in (("d1", "d2"), ("d2", "d1"))
         for t in ("t1", "t2", "t3")},
        id="one-mm-below-the-lower-bound-only-one-of-the-two-is-a-truss",
    ),
    pytest.param(
        None,
        SPACED_ONLY + "detection(d1, 500, 0). detection(d2, 820, 0).",
        {answer("assign(d1,t1) assign(d2,t2)"), answer("assign(d1,t2) assign(d2,t3)"),
         answer("assign(d1,t1) assign(d2,t3)")},
        id="neighbours-exactly-at-the-upper-bound-fit",
    ),
    pytest.param(
        None,
        SPACED_ONLY + "detection(d1, 500, 0). detection(d2, 821, 0).",
        {answer("assign(d1,t1) assign(d2,t3)")},
        id="one-mm-above-the-upper-bound-they-skip-a-truss",
    ),
    pytest.param(
        None,
        "truss(t1, 1). truss(t2, 2). abs_range(t1, 300, 800). abs_range(t2, 300, 800). "
        "tolerance(20). detection(d1, 500, 0). detection(d2, 490, 0).",
        {answer("assign(d1,t1) assign(d2,t2)"), answer("assign(d1,t2) assign(d2,t1)")},
        # 10 mm out of order is within the tolerance: either may be the lower truss
        id="without-spacings-the-order-holds-up-to-the-tolerance",
    ),
]


@pytest.mark.parametrize(("plant", "facts", "expected"), CASES)
def test_optimal_matchings(plant: str | None, facts: str, expected: set[frozenset[str]]) -> None:
    result = run("association", plant, facts, optimal_only=True)
    assert result.exhausted
    assert answers(result, "assign", "outlier") == expected


def test_spacings_that_form_a_cycle_still_ground(tmp_path: Path) -> None:
    # A broken model says t2 hangs above t1 and t1 above t2. geometry.lp sums spacings only up
    # the ranks, so grounding ends (here: neither detection fits) instead of summing round the
    # cycle for ever. In a clingo process of its own, as a grounding that never ends cannot be
    # interrupted.
    facts = tmp_path / "cycle.lp"
    facts.write_text(
        "truss(t1, 1). truss(t2, 2). abs_range(t1, 300, 450). abs_range(t2, 480, 730). "
        "spacing(t1, t2, 180, 280). spacing(t2, t1, 180, 280). tolerance(20). "
        "detection(d1, 400, 0). detection(d2, 600, 0)."
    )
    done = subprocess.run(
        [sys.executable, "-m", "clingo", str(rule_file("association")), str(facts),
         "--opt-mode=optN", "0"],
        capture_output=True, text=True, timeout=10, check=False,
    )
    assert "OPTIMUM FOUND" in done.stdout, done.stderr


def test_shows_only_its_outputs() -> None:
    result = run(
        "association",
        "three_truss",
        "detection(d1, 465, 80). detection(d2, 665, 80).",
        optimal_only=True,
    )
    assert {atom.name for model in result.models for atom in model} == {"assign"}


EMPTY_REGIONS = [(260, 400), (250, 420), (270, 420), (900, 1100), (920, 1060), (930, 1100)]


@pytest.mark.parametrize(
    ("lo", "hi"), EMPTY_REGIONS, ids=[f"{lo}-{hi}" for lo, hi in EMPTY_REGIONS]
)
def test_empty_region_forbids_what_prediction_lp_predicts_inside_it(lo: int, hi: int) -> None:
    # association.lp tests the predicted range by comparing single bounds; prediction.lp computes
    # it with max/min. Both must agree on which matching an empty region forbids.
    seen = "detection(d1, 560, 80). detection(d2, 760, 80)."
    before = run("association", "three_truss_wide", seen, optimal_only=True)
    survivors = set()
    for index, model in enumerate(before.models):
        ranges = _predicted_ranges("three_truss_wide", seen, f"h{index}", atoms(model, "assign", 2))
        if not any(lo <= low and high <= hi for low, high in ranges):
            survivors.add(frozenset(str(atom) for atom in model if atom.name == "assign"))
    after = run(
        "association", "three_truss_wide", f"{seen} empty(e, {lo}, {hi}).", optimal_only=True
    )
    assert survivors  # every region here leaves a hypothesis, so the optimum stays the same
    assert answers(after, "assign") == survivors


def _predicted_ranges(
    plant: str, seen: str, hypothesis: str, assigned: list[tuple[Value, ...]]
) -> list[tuple[int, int]]:
    facts = parse_facts(case_text(plant, seen))
    facts.append(fact("hypothesis", hypothesis, "f"))
    facts += [fact("assoc", hypothesis, Function(str(d)), Function(str(t))) for d, t in assigned]
    result = solve([rule_file("prediction")], facts)
    return [(int(lo), int(hi)) for _, _, lo, hi in atoms(result.models[0], "predicted", 4)]


def _random_case(seed: int) -> str:
    """A small plant with a partial chain of spacings and detections around it (seeded); some
    detections lie exactly at the bound of a relation to the one before."""
    rng = random.Random(seed)
    n = rng.randint(2, 5)
    tol = rng.choice((0, 5, 20, 33))
    text = [f"tolerance({tol})."]
    low = rng.randint(-50, 400)
    bounds = [0]
    for rank in range(1, n + 1):
        lo = low + (rank - 1) * rng.randint(100, 250)
        hi = lo + rng.randint(50, 600)
        text.append(f"truss(t{rank}, {rank}). abs_range(t{rank}, {lo}, {hi}).")
        if rank > 1 and rng.random() < 0.8:  # now and then a truss without a spacing below it
            s_lo = rng.randint(60, 250)
            s_hi = s_lo + rng.randint(0, 120)
            text.append(f"spacing(t{rank - 1}, t{rank}, {s_lo}, {s_hi}).")
            bounds += [s_lo - 2 * tol, s_hi + 2 * tol]
    top = low + n * 300
    z = rng.randint(low - 100, top)
    for d in range(1, rng.randint(2, 6) + 1):
        z = z + rng.choice(bounds) + rng.choice((-1, 0, 1)) if rng.random() < 0.5 else \
            rng.randint(low - 100, top)
        text.append(f"detection(d{d}, {z}, 0).")
    if rng.random() < 0.3:
        e = rng.randint(low, top)
        text.append(f"empty(e1, {e}, {e + rng.randint(20, 300)}).")
    return " ".join(text)


@pytest.mark.parametrize("seed", range(40))
def test_the_height_buckets_change_no_answer(seed: int) -> None:
    # The relation checks ground through height buckets; their width trades rules for
    # comparisons and must not change an answer. A width of 10^9 puts every candidate into one
    # bucket, where the checks compare the two heights of every pair: the plain reading.
    facts = parse_facts(_random_case(seed))
    seen = {
        width: {
            frozenset(str(atom) for atom in model)
            for model in solve([rule_file("association")], facts, optimal_only=True,
                               options=() if width is None else (f"--const=bucket={width}",)).models
        }
        for width in (None, 1, 7, 10**9)
    }
    assert seen[None] == seen[1] == seen[7] == seen[10**9], _random_case(seed)
