"""Scoring by the paper's rules (section V.C) on hand-made cases."""

from __future__ import annotations

import doctest

import pytest

import sim.scoring
from reasoner.vocabulary import local_name
from sim.scoring import (
    hypothesis_complete,
    hypothesis_correct,
    outcome,
    score_detections,
)

TRUTH = [
    ("truss1", (0.87, 0.0, 0.35)),
    ("truss2", (0.87, 0.0, 0.58)),
    ("truss3", (0.87, 0.0, 0.81)),
    (None, (0.95, 0.20, 0.60)),  # a truss of the neighbouring plant
]
DETECTIONS = {
    "d1": (0.87, 0.02, 0.37),  # truss1, 2.8 cm off
    "d2": (0.87, 0.0, 0.63),  # truss2, 5 cm off
    "d3": (0.95, 0.21, 0.60),  # the neighbour's truss
    "d4": (0.87, 0.0, 0.70),  # between truss2 and truss3: a merge, wrong
}


def test_the_module_examples_hold():
    outcome = doctest.testmod(sim.scoring)
    assert outcome.attempted > 0 and outcome.failed == 0


def test_precision_counts_any_real_truss_and_recall_only_the_modelled_plant():
    score = score_detections(list(DETECTIONS.values()), TRUTH)
    assert score.correct_detections == 3 and score.detections == 4
    assert score.precision == pytest.approx(0.75)
    assert score.detected_trusses == 2 and score.trusses == 3
    assert score.recall == pytest.approx(2 / 3)


def test_six_centimetres_is_the_border():
    assert score_detections([(0.87, 0.0, 0.4099)], TRUTH).precision == 1.0
    assert score_detections([(0.87, 0.0, 0.4101)], TRUTH).precision == 0.0


def test_no_detections_means_full_precision_and_no_recall():
    score = score_detections([], TRUTH)
    assert score.precision == 1.0 and score.recall == 0.0


def test_a_hypothesis_is_correct_only_if_each_association_is_right():
    assert hypothesis_correct({"d1": "truss1", "d2": "truss2"}, DETECTIONS, TRUTH)
    assert not hypothesis_correct({"d1": "truss2"}, DETECTIONS, TRUTH)
    # d3 is a correct detection, but of the neighbour, not of truss3.
    assert not hypothesis_correct({"d1": "truss1", "d3": "truss3"}, DETECTIONS, TRUTH)
    assert not hypothesis_correct({"d9": "truss1"}, DETECTIONS, TRUTH)
    assert not hypothesis_correct({}, DETECTIONS, TRUTH)


def test_iris_map_to_local_names():
    iri = "https://w3id.org/hypograph/plant/three_truss/truss1"
    assert local_name(iri) == "truss1"
    assert local_name("urn:x#truss2") == "truss2"
    assert hypothesis_correct({"d1": iri}, DETECTIONS, TRUTH, name_of=local_name)


def test_complete_means_every_model_truss_is_associated():
    assert hypothesis_complete({"a": "truss1", "b": "truss2", "c": "truss3"}, TRUTH)
    assert not hypothesis_complete({"a": "truss1", "b": "truss2"}, TRUTH)


@pytest.mark.parametrize(
    ("status", "concluded", "open_hypotheses", "expected"),
    [
        ("done", {"d1": "truss1", "d2": "truss2", "d5": "truss3"}, [], "true"),
        # Done, but the conclusion misses truss3: not complete.
        ("done", {"d1": "truss1", "d2": "truss2"}, [], "false"),
        # Done with a wrong association.
        ("done", {"d1": "truss1", "d2": "truss3", "d5": "truss2"}, [], "false"),
        # Undetermined, and the correct (partial) hypothesis is among the open ones.
        ("undetermined", None, [{"d2": "truss3"}, {"d2": "truss2"}], "undetermined"),
        # Undetermined, and every open hypothesis is wrong.
        ("undetermined", None, [{"d2": "truss1"}, {"d4": "truss3"}], "false"),
        ("undetermined", None, [], "false"),
    ],
    ids=["true", "incomplete", "wrong conclusion", "undetermined", "all wrong", "none open"],
)
def test_outcome_of_an_episode(status, concluded, open_hypotheses, expected):
    detections = {**DETECTIONS, "d5": (0.88, 0.01, 0.80)}
    assert outcome(status, concluded, open_hypotheses, detections, TRUTH) == expected
