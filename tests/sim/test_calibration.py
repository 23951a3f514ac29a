"""The calibration tool runs Skill A over situations and reports scores beside the paper's."""

from __future__ import annotations

import doctest
import json

import sim.rig
from sim.calibration import calibrate, format_table, main
from sim.camera import CameraModel
from sim.rig import Rig, RigConfig
from sim.scenario import find_scenario, load_scenario


def test_the_rig_example_runs():
    assert doctest.testmod(sim.rig).failed == 0


def test_one_episode_of_situation_2_1_scores_like_the_paper():
    # The lowest truss is hidden: two of three trusses found, as the paper's recall of 67 %.
    with Rig(config=RigConfig(camera=CameraModel(width=160, height=120))) as rig:
        result = calibrate(load_scenario(find_scenario("2.1")), 1, rig)
    assert result.episodes == 1 and result.paper == (98, 67)
    assert round(result.recall) == 67
    assert result.precision == 100.0
    assert result.viewpoints == 4 and result.unreachable == 0
    assert "2.1" in format_table([result])


def test_the_command_line_prints_json(capsys):
    assert main(["--episodes", "1", "--situations", "1", "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    assert row["situation"] == "1" and row["recall"] == 100.0
