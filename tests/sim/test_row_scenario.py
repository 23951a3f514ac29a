"""Row scenarios: the shipped rows parse, a sampled visit is the row seen from the base's stop,
and bad row files fail in one line naming the file and the key."""

from __future__ import annotations

import itertools
import math
import re
from pathlib import Path

import pytest

from reasoner.errors import InputError, ScenarioError
from reasoner.world_model import WorldModel
from sim import row_scenario
from sim.row import load_row, prepare_row, sample_row
from sim.scenario import SCENARIO_DIR

ROWS = SCENARIO_DIR / "rows"

GOOD = """
name = "r"
episodes = 1
seed = 1

[row]
standoff = 0.95

[[plant]]
name = "a"
prior = "three_truss"
position = [0.95, 0.0]
stem_height = 1.4
[[plant.truss]]
model = "truss1"
height = 0.35

[[plant]]
name = "b"
prior = "four_truss"
position = [0.95, 0.4]
stem_height = 1.4
[[plant.truss]]
model = "truss1"
height = 0.30
azimuth = 1.5708
[[plant.leaf]]
occludes = "truss1"
"""


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "row.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_the_six_plant_row_mixes_three_and_four_truss_plants_a_greenhouse_spacing_apart() -> None:
    row = load_row(ROWS / "row_6.toml")
    assert [p.name for p in row.plants] == [f"plant{i}" for i in range(1, 7)]
    assert {p.prior for p in row.plants} == {"three_truss", "four_truss"}
    stems = [p.stem_position for p in sample_row(row, 0).plants]
    gaps = [math.dist(a, b) for a, b in itertools.pairwise(stems)]
    assert all(0.3 <= g <= 0.6 for g in gaps), gaps


def test_the_generated_row_draws_twenty_plants_from_its_scenarios() -> None:
    row = load_row(ROWS / "row_20.toml")
    assert len(row.plants) == 20 and row.plants[0].name == "plant01"
    assert {p.prior for p in row.plants} == {"three_truss", "four_truss"}
    ys = [p.stem_position[1] for p in sample_row(row, 0).plants]
    assert all(0.30 <= b - a <= 0.45 for a, b in itertools.pairwise(ys))
    # drawn from the row's seed: the same plants every time
    assert [p.prior for p in load_row(ROWS / "row_20.toml").plants] == [p.prior for p in row.plants]


def test_a_visit_is_the_row_in_the_robot_frame_of_the_base_stopped_before_the_plant(
        tmp_path: Path) -> None:
    row = load_row(_write(tmp_path, GOOD))
    sampled = sample_row(row, 0)
    scene = sampled.visit(1)
    assert scene.stem_position == pytest.approx((0.95, 0.0))
    # plant b's truss is its own model truss; plant a's is a neighbour's (an extra one for b)
    assert [(t.model, t.plant) for t in scene.trusses] == [("truss1", None), ("truss1", "a")]
    assert [n.plant for n in scene.neighbours] == ["a"]
    assert scene.neighbours[0].position == pytest.approx((0.95, -0.4))
    assert scene.ground_truth()[1][0] is None
    assert sampled.poses(1) == {"a": pytest.approx((0.95, -0.4)), "b": pytest.approx((0.95, 0.0))}
    # azimuth 1.5708 hangs b's truss towards a (-y), 8 cm off its stem
    assert scene.trusses[0].center[1] == pytest.approx(-0.08, abs=1e-6)


@pytest.mark.parametrize(("old", "new", "message"), [
    ('seed = 1\n', '', "missing key 'seed'"),
    ('standoff = 0.95', 'standoff = 0.95\nwidth = 2', "[row]: unknown key 'width'"),
    ('standoff = 0.95', 'standoff = -1.0', "[row]: keys 'standoff' and 'reach' must be positive"),
    ('name = "b"', 'name = "a"', "[[plant]] #2: name 'a' is used twice"),
    ('name = "b"\nprior = "four_truss"', 'name = "b"\nprior = "five_truss"',
     "[[plant]] #2 (b): key 'prior'"),
    ('position = [0.95, 0.4]', 'position = [0.95]',
     "[[plant]] #2 (b): key 'position' must be a list of 2 values or ranges"),
    ('height = 0.30', 'height = [0.40, 0.30]',
     "[[plant]] #2 (b): [[plant.truss]] #1: key 'height': range low 0.4 > high 0.3"),
    ('model = "truss1"\nheight = 0.35', 'height = 0.35\nposition = [0.9, 0.2]',
     "[[plant]] #1 (a): [[plant.truss]] #1: a truss of a row names its model truss"),
    ('occludes = "truss1"', 'occludes = "truss3"',
     "[[plant]] #2 (b): [[plant.leaf]] #1: occludes = 'truss3' names no truss"),
    ('standoff = 0.95', 'standoff = 0.95\ncount = 3',
     "[row]: give either [[plant]] tables or a generated row"),
])
def test_a_bad_row_file_fails_in_one_line_naming_the_file_and_the_key(
        tmp_path: Path, old: str, new: str, message: str) -> None:
    assert old in GOOD
    path = _write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(ScenarioError) as caught:
        load_row(path)
    text = str(caught.value)
    assert text.startswith(f"{path}: ") and message in text and "\n" not in text, text


@pytest.mark.parametrize(("table", "message"), [
    ('count = 3\nspacing = [0.3, 0.4]', "[row]: a generated row needs 'scenarios'"),
    ('count = 3\nspacing = [0.0, 0.4]\nscenarios = ["1"]', "[row]: key 'spacing' must be positive"),
    ('count = 0\nspacing = [0.3, 0.4]\nscenarios = ["1"]', "[row]: key 'count' must be at least 1"),
    ('count = 3\nspacing = [0.3, 0.4]\nscenarios = ["nowhere"]',
     "[row]: key 'scenarios': no scenario file or shipped scenario 'nowhere'"),
    ('', "a row needs [[plant]] tables or [row] count, spacing and scenarios"),
])
def test_a_bad_generated_row_names_the_key(tmp_path: Path, table: str, message: str) -> None:
    path = _write(tmp_path, f'name = "g"\nepisodes = 1\nseed = 1\n[row]\n{table}\n')
    with pytest.raises(ScenarioError) as caught:
        load_row(path)
    assert str(caught.value).startswith(f"{path}: ") and message in str(caught.value)


def test_a_truss_the_plants_model_does_not_have_fails_when_the_row_is_prepared(
        tmp_path: Path) -> None:
    row = load_row(_write(tmp_path, GOOD.replace('model = "truss1"\nheight = 0.35',
                                                 'model = "truss4"\nheight = 0.35')))
    with pytest.raises(ScenarioError, match=r"\[\[plant\]\] #1 \(a\): \[\[plant.truss\]\] #1: "
                                            r"model = 'truss4' is not a truss of plant model"):
        prepare_row(WorldModel(), row)


def test_an_unknown_plant_names_the_rows_plants(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=re.escape("has no plant 'c' (its plants: a, b)")):
        load_row(_write(tmp_path, GOOD)).plant("c")


def test_a_row_file_that_is_not_toml_says_so(tmp_path: Path) -> None:
    path = _write(tmp_path, "name = \n")
    with pytest.raises(ScenarioError, match="TOML syntax error"):
        load_row(path)


DOC = (Path(__file__).resolve().parents[2] / "docs" / "rows.md").read_text()


def test_the_documented_example_is_a_row_hypograph_reads(tmp_path: Path) -> None:
    (example,) = re.findall(r"```toml\n(.*?)```", DOC, re.DOTALL)
    row = load_row(_write(tmp_path, example))
    assert [(p.name, p.prior) for p in row.plants] == [("plant1", "three_truss")]


@pytest.mark.parametrize("keys", ["_TOP_KEYS", "_ROW_KEYS", "_PLANT_KEYS"])
def test_every_key_of_a_row_file_is_documented(keys: str) -> None:
    for key in getattr(row_scenario, keys):
        assert f"`{key}`" in DOC or f"`[{key}]`" in DOC or f"`[[{key}]]`" in DOC \
            or f"`[[plant.{key}]]`" in DOC, key


def test_a_generated_plant_whose_scenario_names_a_truss_its_model_lacks_names_both(
        tmp_path: Path) -> None:
    drawn = tmp_path / "odd.toml"
    drawn.write_text('name = "odd"\nprior = "three_truss"\nepisodes = 1\nseed = 1\n'
                     '[plant]\nposition = [0.95, 0.0]\nstem_height = 1.4\n'
                     '[[truss]]\nmodel = "truss4"\nheight = 0.3\n', encoding="utf-8")
    path = _write(tmp_path, 'name = "g"\nepisodes = 1\nseed = 1\n[row]\ncount = 2\n'
                            'spacing = 0.4\nscenarios = ["odd.toml"]\n')
    with pytest.raises(ScenarioError) as caught:
        prepare_row(WorldModel(), load_row(path))
    assert str(caught.value).startswith(f"{path}: plant plant1: {drawn}: [[truss]] #1: "
                                        "model = 'truss4' is not a truss of plant model")
