"""The rig's skill executors on the simulated rig: what they hand the world model."""

from __future__ import annotations

from reasoner.rig_skills import RigSkills
from reasoner.skill_request import look_request
from sim.camera import CameraModel
from sim.rig import Rig, RigConfig
from sim.run import setup_episode


def test_a_look_that_sees_nothing_reports_the_bands_the_camera_covered() -> None:
    # Situation 1 has no truss above 1 m: a look there sees nothing, and the record says which
    # heights the camera covered, so that the query machine can count them as seen empty.
    setup = setup_episode("1")
    camera = CameraModel(width=160, height=120)
    with setup.wm as wm, Rig(setup.episode, RigConfig(camera=camera)) as rig:
        look = next(s for s in wm.skills() if s.capability == "TargetedLook")
        truss = wm.trusses(setup.plant)[0]
        record = RigSkills(rig).look_around(look_request(wm, setup.plant, look, truss.iri,
                                                         (1.05, 1.15)))
    assert "nothing_seen" in record.events and record.detections == []
    assert record.covered and any(lo <= 1.05 and hi >= 1.15 for lo, hi in record.covered)
