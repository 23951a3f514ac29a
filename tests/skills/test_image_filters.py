"""The detector's image filters, computed only where they matter, against the full filters they
stand for: the same pixels out, bit for bit."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from skills.perception import _depth_edges, fill_holes


def _median_filled(depth: np.ndarray) -> np.ndarray:
    # The full filter: a 3x3 median of the frame (no return as 0), taken where depth is missing.
    smooth = ndimage.median_filter(np.nan_to_num(depth, nan=0.0), size=3)
    return np.where(np.isnan(depth) & (smooth > 0), smooth, depth)


def _random_depths(count: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    frames = []
    for _ in range(count):
        rows, cols = (int(n) for n in rng.integers(1, 14, 2))
        depth = rng.uniform(0.12, 1.6, (rows, cols))
        depth[rng.random((rows, cols)) < rng.uniform(0.0, 1.0)] = np.nan
        frames.append(depth)
    return frames


def test_holes_are_filled_as_the_full_median_filter_fills_them() -> None:
    # Small frames of every density of holes, so edges, corners and single rows are all hit.
    for depth in _random_depths(2000, seed=1):
        assert np.array_equal(fill_holes(depth), _median_filled(depth), equal_nan=True), depth


def test_a_hole_most_of_whose_neighbours_see_is_filled_and_one_at_the_edge_of_a_surface_not() -> None:
    depth = np.full((5, 6), np.nan)
    depth[1:4, 1:4] = [[0.5, 0.6, 0.7], [0.8, np.nan, 0.9], [1.0, 1.1, 1.2]]
    filled = fill_holes(depth)
    assert filled[2, 2] == np.median([0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 0.0])
    assert np.isnan(filled[0, 0]) and np.isnan(filled[2, 4])  # 1 and 3 neighbours see
    assert np.array_equal(filled, _median_filled(depth), equal_nan=True)


def test_a_frame_without_holes_is_returned_as_it_is() -> None:
    depth = np.full((4, 4), 0.7)
    assert fill_holes(depth) is depth


def test_depth_edges_mark_the_far_pixel_of_each_jump() -> None:
    depth = np.array([[0.50, 0.50, 0.60],
                      [0.50, np.nan, 0.505],
                      [0.70, 0.50, 0.50]])
    expected = np.array([[False, False, True],
                         [False, False, False],
                         [True, False, False]])
    assert np.array_equal(_depth_edges(depth, 0.012), expected)
