"""The scenario format as docs/scenarios.md and the README give it is the one hypograph reads."""

from __future__ import annotations

import contextlib
import io
import json
import re
import shutil
import tomllib
from pathlib import Path

import pytest

from reasoner.cli import main
from sim import scenario_parser
from sim.scenario import find_scenario
from tests.conftest import DATA

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "scenarios.md").read_text()


def _toml_blocks(text: str) -> list[str]:
    return re.findall(r"```toml\n(.*?)```", text, re.DOTALL)


def test_the_documented_example_is_the_shipped_situation_2_1() -> None:
    (example,) = _toml_blocks(DOC)
    assert tomllib.loads(example) == tomllib.loads(find_scenario("2.1").read_text())


@pytest.mark.parametrize("keys", ["_TOP_KEYS", "_PLANT_KEYS", "_TRUSS_KEYS", "_LEAF_KEYS"])
def test_every_key_the_parser_accepts_is_documented(keys: str) -> None:
    for key in getattr(scenario_parser, keys):
        assert f"`{key}`" in DOC or f"`[{key}]`" in DOC or f"`[[{key}]]`" in DOC, key


def _run(argv: list[str]) -> tuple[int, str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(argv)
    return code, out.getvalue()


def test_the_readme_episode_on_your_own_model_runs_as_written(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    # README: mkdir -p my && cp tests/data/five_truss.ttl my/, then my/five_truss.toml as shown;
    # prior = "five_truss.ttl" is found beside the scenario, whatever the current folder.
    (scenario,) = [b for b in _toml_blocks((ROOT / "README.md").read_text())
                   if 'prior = "five_truss.ttl"' in b]
    my = tmp_path / "my"
    my.mkdir()
    shutil.copy(DATA / "five_truss.ttl", my)
    (my / "five_truss.toml").write_text(scenario)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    store = str(tmp_path / "wm")
    code, out = _run(["run", "--scenario", str(my / "five_truss.toml"), "--json", "--width", "160",
                      "--store", store])
    assert code == 0
    report = json.loads(out)
    assert report["plant"] == "five_truss" and len(report["ground_truth"]) == 5
    assert report["evaluation"]["outcome"] == "true", report["evaluation"]
    assert all(t.startswith("https://w3id.org/hypograph/plant/five_truss/truss")
               for t in report["conclusion"]["trusses"])

    # The plant name is bound to its model: a changed model under it is refused, naming both.
    model = my / "five_truss.ttl"
    model.write_text(model.read_text().replace("hg:zMin 1.10 ;", "hg:zMin 1.12 ;"))
    capsys.readouterr()
    code, _ = _run(["run", "--scenario", str(my / "five_truss.toml"), "--store", store])
    err = capsys.readouterr().err
    assert code == 1 and "plant 'five_truss' is already loaded" in err and str(model) in err
    code, _ = _run(["run", "--scenario", str(my / "five_truss.toml"), "--store", store,
                    "--plant", "five_truss_2", "--width", "160"])
    assert code == 0
