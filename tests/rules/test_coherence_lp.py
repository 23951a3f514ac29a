"""coherence.lp: a plant model's windows and spacings leave every truss a height, or say why not."""

from __future__ import annotations

import pytest
from rule_cases import answer, answers, in_any, run

# (plant, facts, expected incoherent/4, empty_window/1 and coherent/0 of the one answer set)
CASES = [
    pytest.param("three_truss", "", answer("coherent"), id="shipped-three-truss-plant-is-coherent"),
    pytest.param("four_truss", "", answer("coherent"), id="shipped-four-truss-plant-is-coherent"),
    pytest.param(
        "contradicting_spacing",
        "",
        answer("incoherent(truss3,truss2,900,950) incoherent(truss3,truss1,1080,1230) "
               "empty_window(truss1) empty_window(truss2) empty_window(truss3)"),
        # truss3 would hang at 1.38 m at the least, above its window (0.66-0.98 m); so would the
        # sum of the spacings from truss1. Nothing is left for any truss of the chain.
        id="spacing-of-900mm-between-windows-200mm-apart-names-both-pairs",
    ),
    pytest.param(
        None,
        "truss(t1, 1). truss(t2, 2). abs_range(t1, 300, 450). abs_range(t2, 900, 1000). "
        "spacing(t1, t2, 100, 200).",
        answer("incoherent(t2,t1,100,200) empty_window(t1) empty_window(t2)"),
        id="spacing-too-short-for-windows-far-apart",
    ),
    pytest.param(
        None,
        "truss(t1, 1). truss(t2, 2). abs_range(t1, 300, 450). abs_range(t2, 650, 700). "
        "spacing(t1, t2, 200, 200).",
        answer("coherent"),
        id="windows-that-meet-the-spacing-at-one-height-are-coherent",
    ),
    pytest.param(
        None,
        "truss(t1, 1). truss(t2, 2). abs_range(t1, 300, 450). abs_range(t2, 650, 700). "
        "spacing(t1, t2, 199, 199).",
        answer("incoherent(t2,t1,199,199) empty_window(t1) empty_window(t2)"),
        id="one-millimetre-short-is-incoherent",
    ),
    pytest.param(
        None,
        "truss(t1, 1). truss(t2, 2). abs_range(t1, 300, 450). abs_range(t2, 650, 700). "
        "spacing(t1, t2, 199, 199). tolerance(1).",
        answer("coherent"),
        id="a-tolerance-widens-windows-and-spacings",
    ),
    pytest.param(
        None,
        "truss(t1, 1). truss(t2, 2). truss(t3, 3). abs_range(t1, 300, 310). "
        "abs_range(t2, 400, 700). abs_range(t3, 650, 660). "
        "spacing(t1, t2, 100, 150). spacing(t2, t3, 100, 150).",
        answer("incoherent(t3,t1,200,300) empty_window(t1) empty_window(t2) empty_window(t3)"),
        # each pair of neighbours fits; truss3 can be no more than 0.61 m high from truss1 up
        id="neighbours-that-fit-and-a-chain-that-does-not",
    ),
    pytest.param(
        None,
        "truss(t1, 1). truss(t2, 2). truss(t3, 3). abs_range(t1, 300, 450). "
        "abs_range(t2, 100, 200). abs_range(t3, 2000, 2100). spacing(t1, t2, 180, 280).",
        answer("incoherent(t2,t1,180,280) empty_window(t1) empty_window(t2)"),
        # t3 has no spacing: nothing relates it, so its own window is all it needs
        id="a-truss-without-spacings-only-needs-its-own-window",
    ),
    pytest.param(
        None,
        "truss(t1, 1). abs_range(t1, 450, 300).",
        answer("empty_window(t1)"),
        id="a-window-upside-down-is-empty",
    ),
]


@pytest.mark.parametrize(("plant", "facts", "expected"), CASES)
def test_coherence(plant: str | None, facts: str, expected: frozenset[str]) -> None:
    result = run("coherence", plant, facts)
    assert len(result.models) == 1 and result.exhausted
    assert answers(result, "incoherent", "empty_window", "coherent") == {expected}


def test_narrowed_windows_of_a_coherent_chain() -> None:
    # t2 hangs 180-280 above t1 (300-450): its window 400-800 is cut to 480-730; t1 and t3 keep
    # theirs, as t2 and t3 can be placed from every height in them.
    result = run("coherence", None,
                 "truss(t1, 1). truss(t2, 2). truss(t3, 3). abs_range(t1, 300, 450). "
                 "abs_range(t2, 400, 800). abs_range(t3, 660, 980). "
                 "spacing(t1, t2, 180, 280). spacing(t2, t3, 180, 280).")
    assert answers(result, "narrowed") == {
        answer("narrowed(t1,300,450) narrowed(t2,480,730) narrowed(t3,660,980)")
    }


@pytest.mark.parametrize("truss", ["t1", "t2", "t3"])
def test_narrowed_window_is_where_association_lp_takes_a_detection_for_that_truss(truss: str) -> None:
    # coherence.lp states association.lp's span/3 on the model alone: a lone detection can be
    # truss T exactly at the heights of T's narrowed window (no tolerance, so no widening).
    model = ("truss(t1, 1). truss(t2, 2). truss(t3, 3). abs_range(t1, 300, 450). "
             "abs_range(t2, 400, 800). abs_range(t3, 660, 980). "
             "spacing(t1, t2, 180, 280). spacing(t2, t3, 180, 280).")
    narrowed = answers(run("coherence", None, model), "narrowed").pop()
    lo, hi = next(tuple(map(int, a[a.index(",") + 1:-1].split(","))) for a in narrowed
                  if a.startswith(f"narrowed({truss},"))
    for z, inside in ((lo - 1, False), (lo, True), (hi, True), (hi + 1, False)):
        matched = in_any(run("association", None, f"{model} detection(d, {z}, 0).",
                             optimal_only=True))
        assert (f"assign(d,{truss})" in matched) is inside, (truss, z)
