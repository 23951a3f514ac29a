"""Tracking tomatoes across views and clustering them into trusses."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from skills.clustering import cluster_trusses
from skills.tracking import TomatoTracker
from skills.types import Vec3


@dataclass(frozen=True)
class Seen:
    position: Vec3
    radius: float = 0.03


def test_observations_within_the_gate_become_one_track_with_the_mean_position():
    tracker = TomatoTracker(gate=0.03)
    tracker.update([Seen((1.0, 0.0, 0.5))])
    tracker.update([Seen((1.02, 0.0, 0.5))])
    (track,) = tracker.tracks()
    assert track.hits == 2
    assert track.position == pytest.approx((1.01, 0.0, 0.5))


def test_observations_beyond_the_gate_start_new_tracks():
    tracker = TomatoTracker(gate=0.03)
    tracker.update([Seen((1.0, 0.0, 0.5))])
    tracker.update([Seen((1.05, 0.0, 0.5))])
    assert len(tracker.tracks()) == 2


def test_two_observations_of_one_image_never_join_the_same_track():
    tracker = TomatoTracker(gate=0.03)
    tracker.update([Seen((1.0, 0.0, 0.5))])
    tracker.update([Seen((1.01, 0.0, 0.5)), Seen((0.99, 0.0, 0.5))])
    assert len(tracker.tracks()) == 2


def test_separate_groups_become_separate_trusses_lowest_first():
    upper = [(0.87, 0.0, 0.80 + 0.03 * i) for i in range(4)]
    lower = [(0.87, 0.0, 0.40 + 0.03 * i) for i in range(3)]
    trusses = cluster_trusses(upper + lower, distance=0.08)
    assert [t.n_tomatoes for t in trusses] == [3, 4]
    assert trusses[0].position == pytest.approx((0.87, 0.0, 0.43))
    assert trusses[0].spread == pytest.approx(0.03 * (2 / 3) ** 0.5)


def test_a_chain_of_close_tomatoes_merges_two_trusses():
    # Single linkage: the fault the paper reports when two trusses hang close together.
    first = [(0.87, 0.0, 0.40), (0.87, 0.0, 0.46)]
    bridge = [(0.87, 0.0, 0.53)]
    second = [(0.87, 0.0, 0.60), (0.87, 0.0, 0.66)]
    assert len(cluster_trusses(first + bridge + second, distance=0.08)) == 1
    assert len(cluster_trusses(first + second, distance=0.08)) == 2


def test_a_lone_tomato_is_not_a_truss():
    assert cluster_trusses([(0.9, 0.0, 0.5)], distance=0.08, min_tomatoes=2) == []
    assert cluster_trusses([], distance=0.08, min_tomatoes=2) == []
    assert len(cluster_trusses([(0.9, 0.0, 0.5)], distance=0.08, min_tomatoes=1)) == 1


def _truss_at(z: float, n: int, y: float = 0.0) -> list[tuple[float, float, float]]:
    # n tomatoes on a small ring around (0.87, y, z), 2.5 cm apart: one single-linkage cluster
    return [(0.87 + 0.03 * math.cos(2 * math.pi * i / n), y + 0.03 * math.sin(2 * math.pi * i / n),
             z + 0.01 * (i % 3)) for i in range(n)]


def test_a_cluster_beyond_the_tomatoes_a_truss_carries_is_split_into_two_trusses() -> None:
    # a model truss and a neighbour's truss 9 cm apart: single linkage merges them
    tomatoes = _truss_at(0.40, 8) + _truss_at(0.44, 7, y=-0.09)
    (merged,) = cluster_trusses(tomatoes, distance=0.085)
    assert merged.n_tomatoes == 15
    parts = cluster_trusses(tomatoes, distance=0.085, split_above=12, typical=8)
    assert sorted(p.n_tomatoes for p in parts) == [7, 8]
    assert min(abs(p.position[1]) for p in parts) < 0.01   # the model truss, on its own again


def test_a_truss_within_the_tomato_slack_is_not_split() -> None:
    tomatoes = _truss_at(0.40, 11)
    assert [d.n_tomatoes for d in cluster_trusses(tomatoes, distance=0.08, split_above=12, typical=8)] == [11]


# the region scan's 18 tomatoes of situation 2.1, episode 5: trusses 2 (10 tomatoes, centre at
# z 0.668) and 3 (8 seen, at 0.864), the lowest of truss 3 near the top of truss 2 (mm-rounded)
_STACKED = [
    (0.807, -0.028, 0.567), (0.833, -0.027, 0.621), (0.824, -0.023, 0.771), (0.838, 0.03, 0.585),
    (0.848, 0.025, 0.64), (0.865, -0.043, 0.671), (0.873, 0.043, 0.689), (0.878, -0.015, 0.718),
    (0.906, 0.025, 0.78), (0.892, 0.022, 0.731), (0.908, -0.032, 0.756), (0.863, 0.044, 0.887),
    (0.894, -0.024, 0.938), (0.851, -0.027, 0.867), (0.821, 0.032, 0.808), (0.924, 0.027, 0.955),
    (0.836, -0.005, 0.823), (0.857, 0.034, 0.84),
]


def test_two_stacked_trusses_are_cut_into_parts_of_no_more_than_a_truss_carries() -> None:
    # average linkage alone cuts them 5 / 13 (13: beyond the 10 + 2 a truss of 6-10 tomatoes
    # may show); Ward's cut, between the trusses, leaves no part beyond
    parts = cluster_trusses(_STACKED, distance=0.085, split_above=12, typical=8)
    assert [p.n_tomatoes for p in parts] == [10, 8]
    assert abs(parts[0].position[2] - 0.668) < 0.01 and abs(parts[1].position[2] - 0.864) < 0.01


def test_a_cut_with_a_part_smaller_than_a_truss_stays_average_linkage_s() -> None:
    # one tomato fewer of each truss (9 and 7): average linkage cuts 5 / 11, no part beyond a
    # truss; a part of 5 may be a truss hidden in part, so that cut stands
    tomatoes = [p for i, p in enumerate(_STACKED) if i not in (7, 11)]
    assert [p.n_tomatoes for p in cluster_trusses(
        tomatoes, distance=0.085, split_above=12, typical=8)] == [5, 11]


def test_known_tomatoes_are_clustered_with_the_rest_and_left_out_after() -> None:
    # 6 of truss 3's tomatoes were seen before on truss 3: left out first, the other 12 would
    # be one cluster (12: no more than a truss may show), truss 2 with 2 of truss 3 at 0.697 m;
    # clustered with them, the 18 are cut between the trusses and truss 2 stands alone
    known = _STACKED[11:17]
    rest = [p for p in _STACKED if p not in known]
    assert [d.n_tomatoes for d in cluster_trusses(
        rest, distance=0.085, split_above=12, typical=8, min_tomatoes=3)] == [12]
    (truss2,) = cluster_trusses(_STACKED, distance=0.085, split_above=12, typical=8,
                                min_tomatoes=3, known=known, gate=0.04)
    assert truss2.n_tomatoes == 10 and abs(truss2.position[2] - 0.668) < 0.01


def test_a_tomato_is_known_within_the_gate_only() -> None:
    # a track 3 cm from a known tomato is that tomato; one 5 cm away is another
    tomatoes = [(0.87, 0.0, 0.40 + 0.06 * i) for i in range(6)]
    known = [(x, y + 0.03, z) for x, y, z in tomatoes[:2]] + [(x, y + 0.05, z) for x, y, z in
                                                              tomatoes[2:4]]
    (left,) = cluster_trusses(tomatoes, distance=0.085, known=known, gate=0.04)
    assert left.n_tomatoes == 4
