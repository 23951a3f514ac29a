"""The camera's sensor noise, as its docstring states it, drawn in the stated order: depth noise,
dropouts, colour noise (a change of order or of the draws changes every episode)."""

from __future__ import annotations

import numpy as np
import pytest

from sim.camera import CameraModel


def _stated(camera: CameraModel, rgb: np.ndarray, buffer: np.ndarray,
            rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    # The model written out plainly: metric depth from the depth buffer, Gaussian noise of
    # a + b z^2, no return beyond the range or at a dropout, Gaussian colour noise.
    near, far = camera.near, camera.far
    depth = far * near / (far - (far - near) * buffer)
    sigma = camera.depth_noise[0] + camera.depth_noise[1] * depth**2
    depth = depth + rng.normal(0.0, 1.0, depth.shape) * sigma
    depth[(depth > camera.max_range) | (rng.random(depth.shape) < camera.dropout)] = 0.0
    noisy = rgb.astype(np.float64) + rng.normal(0.0, camera.color_noise, rgb.shape)
    return np.clip(noisy, 0, 255).astype(np.uint8), depth


@pytest.mark.parametrize("seed", [0, 7, 100])
def test_the_rendered_noise_is_the_stated_model_from_the_same_draws(
        seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    camera = CameraModel(width=40, height=30, dropout=0.2)
    source = np.random.default_rng(seed + 1)
    rgb = source.integers(0, 256, (30, 40, 4), dtype=np.uint8)[:, :, :3]
    buffer = source.random((30, 40)).astype(np.float32).astype(np.float64)
    monkeypatch.setattr(CameraModel, "_render",
                        lambda self, client, pose, flags: (rgb, buffer.copy(), None))
    got_rgb, got_depth = camera.render(0, np.eye(4), np.random.default_rng(seed))
    want_rgb, want_depth = _stated(camera, rgb, buffer, np.random.default_rng(seed))
    assert np.array_equal(got_rgb, want_rgb)
    assert np.array_equal(got_depth, want_depth)
    assert (got_depth == 0).any() and (got_depth > camera.max_range).sum() == 0
