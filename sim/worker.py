"""What the episodes of one worker process of an experiment share: the pybullet rig.

Building a rig connects to pybullet and loads the arm's URDF and meshes, the same for every
episode and about a third of an episode's setup. A worker process of ``hypograph experiment``
calls :func:`start` once (the process pool's initializer); from then on :func:`episode_rig`
hands each episode that process's rig for its camera, with the episode's plant loaded
(:meth:`sim.rig.Rig.load`: new plant, arm at rest, noise reseeded from the episode's seed), so
an episode renders and moves exactly as on a new rig. Elsewhere (``hypograph run``, tests, a
GUI) every episode gets a new rig, closed when it ends.

The validated plant models are remembered per process too, by content, where they are checked
(:func:`reasoner.validation.require_valid_plant`).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from sim.camera import CameraModel
from sim.episode import Episode
from sim.rig import Rig, RigConfig

_reusing = False
_rigs: dict[CameraModel, Rig] = {}
"""This process's rigs, by camera (an experiment uses one)."""


def start() -> None:
    """Make this process reuse one rig across its episodes (a worker's initializer)."""
    global _reusing
    _reusing = True


@contextmanager
def episode_rig(episode: Episode, camera: CameraModel, *, gui: bool = False) -> Iterator[Rig]:
    """A rig with ``episode``'s plant: the worker's, reloaded, once :func:`start` ran; else new.

    A new rig is closed at the end. The worker's rig stays open for the next episode, unless
    the episode raised: then it is closed and dropped, since a plant half built or a pose half
    set could leak into the next episode.
    """
    if not _reusing or gui:
        with Rig(episode, RigConfig(camera=camera, gui=gui)) as new:
            yield new
        return
    rig: Rig | None = _rigs.pop(camera, None)
    try:
        if rig is None:
            rig = Rig(episode, RigConfig(camera=camera))
        else:
            rig.load(episode)
        yield rig
    except BaseException:
        if rig is not None:
            rig.close()
        raise
    _rigs[camera] = rig
