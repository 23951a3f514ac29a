"""An episode's report splits its simulation time into the arm's moves and the images."""

from __future__ import annotations

import pytest

from sim.run import run_episode


def test_the_simulation_is_its_moves_and_its_images() -> None:
    seconds = run_episode("1", 0, width=160)["seconds"]
    assert seconds["moves"] > 0 and seconds["images"] > 0
    assert seconds["moves"] + seconds["images"] == pytest.approx(seconds["simulation"], abs=0.002)
    assert seconds["simulation"] <= seconds["skills"] <= seconds["total"]
