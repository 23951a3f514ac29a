"""Bad input to the simulator's jobs: one line, a non-zero exit, no store and no task left behind.

The rows load the simulator (and so pybullet); the arguments the parser rejects are in
``tests/reasoner/test_cli_errors.py``. Two checks run in a subprocess, because what they guard
against happens below Python: pybullet's banner on file descriptor 2, and a C++ abort.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import pytest

from reasoner.cli import IMAGE_WIDTHS, main
from reasoner.errors import InputError
from sim import camera, experiment
from sim.camera import CameraModel
from sim.run import run_episode

ROOT = Path(__file__).resolve().parents[2]
WIDTH = "160"


@pytest.fixture
def paths(tmp_path: Path) -> dict[str, str]:
    (tmp_path / "binary.toml").write_bytes(bytes(range(256)))
    (tmp_path / "file.txt").write_text("not a folder")
    return {"new": str(tmp_path / "new"), "binary": str(tmp_path / "binary.toml"),
            "file": str(tmp_path / "file.txt")}


@pytest.mark.parametrize(("argv", "message"), [
    pytest.param(["run", "--scenario", "{binary}", "--store", "{new}"],
                 "{binary}: not a text file (a scenario is UTF-8 TOML): byte 128 is 0x80",
                 id="run with a binary scenario"),
    pytest.param(["sim", "--scenario", "{binary}"],
                 "{binary}: not a text file (a scenario is UTF-8 TOML): byte 128 is 0x80",
                 id="sim with a binary scenario"),
    pytest.param(["sim", "--scenario", "1", "--save-images", "{file}/images"],
                 "cannot save images to {file}/images: Not a directory", id="sim --save-images"),
    pytest.param(["run", "--save-images", "{file}/images", "--store", "{new}"],
                 "cannot save images to {file}/images: Not a directory", id="run --save-images"),
])
def test_bad_input_to_a_simulator_job_is_one_line_and_leaves_nothing(
    argv: list[str], message: str, paths: dict[str, str], capsys: pytest.CaptureFixture[str]
) -> None:
    def fill(text: str) -> str:
        for key, value in paths.items():
            text = text.replace("{" + key + "}", value)
        return text

    assert main([fill(a) for a in argv]) == 1
    assert capsys.readouterr().err == f"hypograph: error: {fill(message)}\n"
    assert not Path(paths["new"]).exists(), "no store is created"


def _hypograph(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "reasoner.cli", *argv], capture_output=True,
                          text=True, cwd=ROOT, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})


def test_a_negative_width_is_an_argument_error_not_a_cpp_abort() -> None:
    done = _hypograph("run", "--width", "-5")
    assert done.returncode == 2
    assert done.stderr == ("hypograph: error: argument --width: -5: an image is 16 to 1280 pixels "
                           "wide (see hypograph run --help)\n")


def test_an_error_after_pybullet_is_loaded_is_still_one_line(tmp_path: Path) -> None:
    # the scenario is read after sim (and pybullet, which prints its build time) is imported
    scenario = tmp_path / "binary.toml"
    scenario.write_bytes(b"\xff\xfe")
    done = _hypograph("run", "--scenario", str(scenario), "--width", WIDTH)
    assert done.returncode == 1
    assert done.stderr == (f"hypograph: error: {scenario}: not a text file (a scenario is UTF-8 "
                           "TOML): byte 0 is 0xff\n")


def test_importing_the_simulator_prints_nothing() -> None:
    done = subprocess.run([sys.executable, "-c", "import sim.rig, sim.run"], capture_output=True,
                          text=True, cwd=ROOT, timeout=120)
    assert (done.returncode, done.stdout, done.stderr) == (0, "", "")


def test_the_camera_refuses_sizes_it_cannot_render() -> None:
    assert IMAGE_WIDTHS == camera.IMAGE_WIDTHS, "the command line checks what the camera does"
    for width, height in ((0, 0), (-5, -3), (5000, 3750), (160, 0)):
        with pytest.raises(InputError, match="the width must be 16 to 1280 pixels"):
            CameraModel(width=width, height=height)


@pytest.mark.parametrize(("options", "message"), [
    ({"width": 0}, r"image size 0x0"),
    ({"episode": -1}, r"episode -1: an episode is numbered from 0"),
    ({"seed": -1}, r"seed -1: a seed is a non-negative integer"),
])
def test_run_episode_checks_its_arguments_before_it_opens_the_store(
    options: dict[str, int], message: str, tmp_path: Path
) -> None:
    with pytest.raises(InputError, match=message):
        run_episode("1", store=str(tmp_path / "wm"), **options)
    assert not (tmp_path / "wm").exists()


def test_an_experiment_whose_episodes_all_fail_says_so_and_exits_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # --width 0 is refused by the parser; below it, every episode fails on the camera
    args = argparse.Namespace(quick=False, episodes=2, width=0, out=str(tmp_path), situations="1",
                              jobs=1, scheduler=None, design_time_perception=False,
                              planner="paper")
    assert experiment.cmd_experiment(args) == 1
    captured = capsys.readouterr()
    first = "1#0: InputError: image size 0x0: the width must be 16 to 1280 pixels"
    assert captured.err.splitlines()[-1].startswith(
        f"hypograph: error: every episode failed (2 of 2), so the table has no figures "
        f"(first: {first}")
    table = (tmp_path / "table1.md").read_text()
    assert table in captured.out
    assert "| Nr. of tests | 2 (2 failed) |" in table
    assert "| **Precision** Skill A | — (97) |" in table, "no 100 % from episodes that failed"
    assert "| false | 0 |" in table and "| error (failed to run) | 2 |" in table
    assert "**2 of 2 episodes failed to run**" in table and first in table


def test_failed_episodes_are_counted_apart_from_the_figures() -> None:
    ok = {"scenario": "1", "episode": 0, "viewpoints": 5, "seconds": {"total": 1.0},
          "after_skill_a": {"correct_detections": 1, "detections": 2, "detected_trusses": 1,
                            "trusses": 3},
          "evaluation": {"outcome": "false", "correct_detections": 1, "detections": 2,
                         "detected_trusses": 1, "trusses": 3}}
    failed = {"scenario": "1", "episode": 1, "error": "SkillError: boom"}
    row = experiment.summarise("1", [ok, failed])
    assert (row.tests, row.failed, row.precision_ab) == (2, 1, 50.0)
    assert row.outcomes == {"true": 0, "undetermined": 0, "false": 1, "error": 1}
    assert row.errors == ("1#1: SkillError: boom",)
    table = experiment.table_markdown([row])
    assert "| false | 1 |" in table and "| error (failed to run) | 1 |" in table
    assert "**1 of 2 episodes failed to run**" in table
