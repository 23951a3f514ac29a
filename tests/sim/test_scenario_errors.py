"""Bad scenario files fail at load time with a ScenarioError naming the file and the key."""

from __future__ import annotations

import re

import pytest

from reasoner.errors import InputError, ScenarioError
from sim.scenario import check_against_model, find_scenario, load_scenario

GOOD = """
name = "t"
prior = "three_truss"
episodes = 2
seed = 1

[plant]
position = [0.95, 0.0]
stem_height = 1.4

[[truss]]
model = "truss1"
height = [0.30, 0.42]

[[truss]]
model = "truss2"
above = "truss1"
spacing = [0.19, 0.27]

[[leaf]]
occludes = "truss1"
"""


def write(tmp_path, text: str):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_the_good_file_loads(tmp_path):
    s = load_scenario(write(tmp_path, GOOD))
    assert s.name == "t" and len(s.trusses) == 2 and len(s.leaves) == 1
    e = s.episode(1)
    assert e.seed == 2 and 0.49 <= e.truss("truss2").height <= 0.69


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('seed = 1', 'seed = 1\ncolour = "red"', r"unknown key 'colour'"),
        ('height = [0.30, 0.42]', 'heigth = [0.30, 0.42]',
         r"\[\[truss\]\] #1: unknown key 'heigth'"),
        ('prior = "three_truss"', 'prior = "five_truss"', r"key 'prior'.*five_truss"),
        ('height = [0.30, 0.42]', 'height = [0.42, 0.30]',
         r"#1: key 'height': range low 0.42 > high 0.3"),
        ('height = [0.30, 0.42]', 'height = 1.5', r"#1: .*above the stem top"),
        ('spacing = [0.19, 0.27]', 'spacing = [0.19, 1.2]', r"#2: .*above the stem top"),
        ('height = [0.30, 0.42]', 'height = -0.1', r"#1: .*below the stem base"),
        ('height = [0.30, 0.42]', 'height = nan', r"#1: key 'height' is not a finite number"),
        ('stem_height = 1.4', 'stem_height = inf',
         r"\[plant\]: key 'stem_height' is not a finite number"),
        ('above = "truss1"', 'above = "truss7"', r"#2: above = 'truss7' names no truss"),
        ('occludes = "truss1"', 'occludes = "truss9"', r"\[\[leaf\]\] #1: occludes = 'truss9'"),
        ('episodes = 2', '', r"missing key 'episodes'"),
        ('episodes = 2', 'episodes = "two"', r"key 'episodes' must be an integer"),
        ('model = "truss2"', 'model = "truss1"', r"model 'truss1' is realised twice"),
        ('height = [0.30, 0.42]', 'height = [0.30, 0.42]\nposition = [1.0, 0.2]',
         r"'position' is only for an extra truss"),
        ('occludes = "truss1"', 'occludes = ["truss1", "truss2"]\nchoose = 3',
         r"'choose' must be between 1 and 2"),
    ],
    ids=["unknown top key", "unknown truss key", "unknown prior", "low > high",
         "above the stem", "spacing above the stem", "below 0", "nan", "inf", "unknown above",
         "unknown occludes", "missing key", "wrong type", "duplicate model",
         "position on a model truss", "choose too many"],
)
def test_a_bad_value_names_file_and_key(tmp_path, old, new, message):
    assert old in GOOD
    path = write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(ScenarioError, match=message) as caught:
        load_scenario(path)
    assert str(caught.value).startswith(str(path))
    assert isinstance(caught.value, InputError)


def test_a_toml_syntax_error_names_the_line(tmp_path):
    path = write(tmp_path, GOOD.replace('seed = 1', 'seed = = 1'))
    with pytest.raises(ScenarioError, match=re.escape(str(path)) + r".*line 5"):
        load_scenario(path)


def test_a_missing_file_is_a_scenario_error(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "nope.toml")
    with pytest.raises(ScenarioError, match="no scenario file or shipped scenario"):
        find_scenario("9.9")


def test_an_above_chain_that_loops_is_rejected(tmp_path):
    text = GOOD.replace('model = "truss1"\nheight = [0.30, 0.42]',
                        'model = "truss1"\nabove = "truss2"\nspacing = 0.2')
    with pytest.raises(ScenarioError, match="loops"):
        load_scenario(write(tmp_path, text))


def test_a_truss_name_unknown_to_the_plant_model_is_rejected(tmp_path):
    # The caller gives the model's truss names (from the world model).
    s = load_scenario(write(tmp_path, GOOD))
    check_against_model(s, {"truss1", "truss2", "truss3"})
    with pytest.raises(ScenarioError, match=r"bad.toml: \[\[truss\]\] #2: model = 'truss2'"):
        check_against_model(s, {"truss1"})
    situation_4 = load_scenario(find_scenario("4"))
    with pytest.raises(ScenarioError, match="#4: model = 'truss4' is not a truss"):
        check_against_model(situation_4, {"truss1", "truss2", "truss3"})
