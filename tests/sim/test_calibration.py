"""The calibration tool runs Skill A over situations and reports scores beside the paper's."""

from __future__ import annotations

import doctest
import json

import pytest

import sim.rig
from sim.calibration import calibrate, format_table, main
from sim.camera import CameraModel
from sim.rig import Rig, RigConfig
from sim.scenario import find_scenario, load_scenario


def test_the_rig_example_runs():
    outcome = doctest.testmod(sim.rig)
    assert outcome.attempted > 0 and outcome.failed == 0


@pytest.mark.parametrize("situation", ["2.1", "2.3"])
def test_skill_a_finds_the_trusses_no_leaf_hides_and_lands_near_the_paper(situation):
    # 2.1 hides the lowest truss, 2.3 two random ones: what Skill A can find is in the
    # ground truth of each episode, and the paper's Skill A row is within 10 points of it
    scenario = load_scenario(find_scenario(situation))
    episodes = [scenario.episode(i) for i in range(3)]
    modelled = [{t.model for t in e.trusses if t.model} for e in episodes]
    hidden = [{leaf.occludes for leaf in e.leaves} for e in episodes]
    visible = sum(len(m - h) for m, h in zip(modelled, hidden, strict=True))
    with Rig(config=RigConfig(camera=CameraModel(width=160, height=120))) as rig:
        result = calibrate(scenario, 3, rig)
    assert result.episodes == 3 and result.unreachable == 0 and result.viewpoints > 0
    assert result.recall == pytest.approx(100 * visible / sum(map(len, modelled)))
    paper_precision, paper_recall = result.paper
    assert abs(result.recall - paper_recall) <= 10
    assert result.precision >= paper_precision - 10
    assert situation in format_table([result])


def test_the_command_line_prints_json(capsys):
    assert main(["--episodes", "1", "--situations", "1", "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    assert row["situation"] == "1" and row["recall"] == 100.0
