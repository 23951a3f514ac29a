"""Tracking tomatoes across views and clustering them into trusses."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from skills.base import Vec3
from skills.clustering import cluster_trusses
from skills.tracking import TomatoTracker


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
    assert cluster_trusses([(0.9, 0.0, 0.5)], min_tomatoes=2) == []
    assert cluster_trusses([], min_tomatoes=2) == []
    assert len(cluster_trusses([(0.9, 0.0, 0.5)], min_tomatoes=1)) == 1
