"""The shipped scenarios: the paper's situations, sampled into concrete episodes."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from sim.episode import TRUSS_OFFSET
from sim.scenario import check_against_model, find_scenario, load_scenario, shipped_scenarios

PAPER_TESTS = {"1": 60, "2.1": 20, "2.2": 20, "2.3": 20, "3.1": 20, "3.2": 20, "3.3": 20,
               "4": 20}
BEYOND_THE_PAPER = {"5.1": ("three_truss", 20), "5.2": ("three_truss", 20),
                    "5.3": ("four_truss", 20)}
"""Harder situations of our own, where the choice of test matters."""


def scenario(name: str):
    return load_scenario(find_scenario(name))


def test_every_situation_of_the_paper_ships_with_its_number_of_tests():
    loaded = {load_scenario(p).name: load_scenario(p) for p in shipped_scenarios()}
    assert {name: s.episodes for name, s in loaded.items() if name in PAPER_TESTS} == PAPER_TESTS
    assert loaded["4"].prior == "four_truss"
    assert all(s.prior == "three_truss" for n, s in loaded.items() if n in PAPER_TESTS and n != "4")
    assert {name: (s.prior, s.episodes) for name, s in loaded.items()
            if name not in PAPER_TESTS} == BEYOND_THE_PAPER
    assert all(s.prior_path is not None and s.prior_path.is_file() for s in loaded.values())


def test_scenarios_are_found_by_name_stem_or_path():
    path = find_scenario("2.1")
    assert path.name == "situation_2_1.toml"
    assert find_scenario("situation_2_1") == path == find_scenario(path)


@pytest.mark.parametrize("name", sorted(PAPER_TESTS))
def test_scenario_truss_names_exist_in_their_plant_model(name):
    s = scenario(name)
    count = 4 if name == "4" else 3
    check_against_model(s, {f"truss{i}" for i in range(1, count + 1)})


def test_the_same_seed_gives_the_same_episode_and_another_index_another():
    s = scenario("2.3")
    assert s.episode(3) == s.episode(3)
    assert s.episode(3) != s.episode(4)
    shifted = s.episode(0, seed=s.seed + 3)
    assert (shifted.trusses, shifted.leaves) == (s.episode(3).trusses, s.episode(3).leaves)


def test_situation_1_trusses_hang_where_the_scenario_says():
    s = scenario("1")
    for index in range(10):
        e = s.episode(index)
        heights = [t.height for t in e.trusses]
        assert 0.30 <= heights[0] <= 0.42
        assert all(0.19 <= b - a <= 0.27 for a, b in itertools.pairwise(heights))
        assert e.leaves == ()
        for truss in e.trusses:
            # Centre 8 cm from the stem axis, on the robot's side within +-0.6 rad.
            offset = np.subtract(truss.center[:2], e.stem_position)
            assert np.linalg.norm(offset) == pytest.approx(TRUSS_OFFSET)
            towards_robot = -np.asarray(e.stem_position) / np.linalg.norm(e.stem_position)
            assert math.acos(float(offset @ towards_robot) / TRUSS_OFFSET) <= 0.6 + 1e-9
            # The centre is the centroid of its 6-10 tomatoes of radius 2-3.5 cm.
            tomatoes = np.array([t.center for t in truss.tomatoes])
            assert 6 <= len(tomatoes) <= 10
            assert tomatoes.mean(axis=0) == pytest.approx(truss.center, abs=1e-9)
            assert all(0.02 <= t.radius <= 0.035 for t in truss.tomatoes)


def test_azimuth_zero_faces_the_robot():
    from sim.episode import stem_truss_center

    x, y, z = stem_truss_center((0.95, 0.0), 0.4, 0.0)
    assert (x, y, z) == pytest.approx((0.87, 0.0, 0.4))
    x, y, _ = stem_truss_center((0.95, 0.0), 0.4, math.pi / 2)  # counter-clockwise: -y side
    assert (x, y) == pytest.approx((0.95, -0.08))


def test_a_leaf_hangs_between_its_truss_and_the_robot():
    e = scenario("2.1").episode(0)
    (leaf,) = e.leaves
    truss = e.truss("truss1")
    assert leaf.occludes == "truss1"
    assert math.hypot(*leaf.center[:2]) < math.hypot(*truss.center[:2]) - 0.09
    assert leaf.center[2] == pytest.approx(truss.center[2], abs=0.011)


def test_two_random_trusses_are_hidden_in_situation_2_3():
    hidden = set()
    for index in range(20):
        leaves = scenario("2.3").episode(index).leaves
        assert len(leaves) == 2 and leaves[0].occludes != leaves[1].occludes
        hidden.update(leaf.occludes for leaf in leaves)
    assert hidden == {"truss1", "truss2", "truss3"}


def test_situation_3_adds_a_truss_of_another_plant_to_the_ground_truth():
    e = scenario("3.1").episode(0)
    truth = e.ground_truth()
    assert [name for name, _ in truth] == ["truss1", "truss2", "truss3", None]
    extra = e.trusses[-1]
    assert 0.13 <= abs(extra.center[1] - e.stem_position[1]) <= 0.20
    assert min(abs(extra.height - t.height) for t in e.trusses[:3]) <= 0.10 + 1e-9
    for index in range(5):
        middle = scenario("3.2").episode(index)
        heights = sorted(t.height for t in middle.trusses[:3])
        extra = middle.trusses[-1].height
        assert any(a < extra < b for a, b in itertools.pairwise(heights))


def test_situation_4_has_four_trusses_and_one_leaf():
    e = scenario("4").episode(0)
    assert [t.model for t in e.trusses] == ["truss1", "truss2", "truss3", "truss4"]
    assert len(e.leaves) == 1
