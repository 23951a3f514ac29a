"""Row scenarios: several named plants along a greenhouse row, and the robot's base moving by them.

A row scenario is a TOML file::

    name = "row6"
    description = "six plants, trusses on either side"
    episodes = 1
    seed = 1200                      # episode i uses seed + i

    [row]
    standoff = 0.95                  # the worked stem stands this far in front of the base (x)
    stop = [[-0.02, 0.02], [-0.02, 0.02]]   # optional: where the base stops off the nominal
                                     # (x, y), sampled per visit (default: exactly there)
    reach = 1.0                      # optional: plants within this distance along the row of
                                     # the worked one are in the scene and posed (default 1.0 m)

    [[plant]]                        # explicit plants, ordered along the row (+y)
    name = "plant1"
    prior = "three_truss"            # ontology/plants/three_truss.ttl, or a .ttl path
    position = [0.95, 0.0]           # stem base (x, y) in the row frame
    stem_height = 1.4
    [[plant.truss]]                  # as a scenario's [[truss]]; azimuth 0 faces the robot's
    model = "truss1"                 # side of the row (-x); every truss names its model truss
    height = [0.30, 0.42]
    azimuth = [1.2, 1.6]
    [[plant.leaf]]                   # as a scenario's [[leaf]]
    occludes = "truss1"

or, instead of ``[[plant]]``, a generated row in ``[row]``: ``count = 20`` plants named
``plant01``…, ``spacing = [0.30, 0.40]`` m between consecutive stems (sampled per episode), and
``scenarios = ["situation_2_1", "plants/sideways_four.toml"]``: each plant is drawn (once, from
the row's seed) from one of these single-plant scenarios, whose prior, stem, trusses and leaves
it takes (its stem x from the scenario; its extra trusses are left out: the neighbours in the
scene are real plants now). The row frame is the robot base frame at the start.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from reasoner.errors import InputError, ScenarioError
from reasoner.resources import plant_model_path
from sim.scenario import find_scenario, load_scenario
from sim.scenario_parser import ScenarioParser
from sim.scenario_spec import Param, PlantSpec, Scenario

_TOP_KEYS = {"name", "description", "episodes", "seed", "row", "plant"}
_ROW_KEYS = {"standoff", "stop", "reach", "count", "spacing", "scenarios"}
_PLANT_KEYS = {"name", "prior", "position", "stem_height", "stem_radius", "truss", "leaf"}
_GENERATED = ("count", "spacing", "scenarios")


@dataclass(frozen=True)
class RowPlant:
    """One plant of a row, unsampled.

    Attributes:
        name: its name in the world model (unique in the row).
        prior: the plant model it is worked against, as the file names it.
        prior_path: that model's file.
        scenario: its stem, trusses and leaves as a single-plant scenario whose stem stands at
            (x, 0) (``drawn_from``'s name for a generated plant, else the plant's name).
        y: its stem's y in the row frame; None in a generated row (placed by ``spacing``).
    """

    name: str
    prior: str
    prior_path: Path
    scenario: Scenario
    y: Param | None


@dataclass(frozen=True)
class RowScenario:
    """A parsed, validated row scenario; :func:`sim.row.sample_row` samples its episodes."""

    name: str
    description: str
    episodes: int
    seed: int
    standoff: float
    stop: tuple[Param, Param]
    reach: float
    spacing: Param | None
    plants: tuple[RowPlant, ...]
    path: Path

    def plant(self, name: str) -> RowPlant:
        """The plant called ``name``.

        Raises:
            InputError: naming the plants of the row if there is none by that name.
        """
        for plant in self.plants:
            if plant.name == name:
                return plant
        names = ", ".join(p.name for p in self.plants)
        raise InputError(f"row {self.name!r} has no plant {name!r} (its plants: {names})")


def load_row(path: str | Path) -> RowScenario:
    """Parse and validate a row scenario file.

    Raises:
        ScenarioError: one line naming the file and the key (or line) that is wrong.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise ScenarioError(f"{path}: cannot read row scenario file: {error.strerror}") from error
    except UnicodeDecodeError as error:
        raise ScenarioError(f"{path}: not a text file (a row scenario is UTF-8 TOML)") from error
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"{path}: TOML syntax error: {error}") from error
    return _RowParser(path).row(data)


class _RowParser(ScenarioParser):
    """The row's own tables; a plant's trusses, leaves and values are checked as in a scenario."""

    def row(self, data: Mapping[str, Any]) -> RowScenario:
        self.keys(data, _TOP_KEYS, "")
        for key in ("name", "episodes", "seed", "row"):
            if key not in data:
                raise self.fail("", f"missing key {key!r}")
        table = data["row"]
        if not isinstance(table, dict):
            raise self.fail("", "'row' must be a table ([row])")
        where = "[row]: "
        self.keys(table, _ROW_KEYS, where)
        episodes, seed = self.episodes_and_seed(data)
        standoff = self.number(table.get("standoff", 0.95), where, "standoff")
        reach = self.number(table.get("reach", 1.0), where, "reach")
        if standoff <= 0 or reach <= 0:
            raise self.fail(where, "keys 'standoff' and 'reach' must be positive")
        sx, sy = self.vector(table.get("stop", [0.0, 0.0]), 2, where, "stop")
        generated = [k for k in _GENERATED if k in table]
        if "plant" in data and generated:
            raise self.fail(where, f"give either [[plant]] tables or a generated row "
                                   f"({', '.join(_GENERATED)}), not both")
        spacing = None
        if "plant" in data:
            plants = tuple(self.row_plant(t, i)
                           for i, t in enumerate(self.tables(data, "plant"), 1))
        elif generated:
            missing = [k for k in _GENERATED if k not in table]
            if missing:
                raise self.fail(where, f"a generated row needs {', '.join(map(repr, missing))}")
            spacing = self.param(table["spacing"], where, "spacing")
            if spacing.low <= 0:
                raise self.fail(where, "key 'spacing' must be positive")
            plants = self.generated(table, seed)
        else:
            raise self.fail("", "a row needs [[plant]] tables or [row] count, spacing and "
                                "scenarios")
        if not plants:
            raise self.fail("", "a row needs at least one plant")
        names = [p.name for p in plants]
        for i, name in enumerate(names, 1):
            if name in names[: i - 1]:
                raise self.fail(f"[[plant]] #{i}: ", f"name {name!r} is used twice")
        return RowScenario(
            name=self.string(data["name"], "", "name"),
            description=self.string(data.get("description", ""), "", "description"),
            episodes=episodes, seed=seed, standoff=standoff, stop=(sx, sy), reach=reach,
            spacing=spacing, plants=plants, path=self.path)

    def row_plant(self, table: Mapping[str, Any], i: int) -> RowPlant:
        where = f"[[plant]] #{i}: "
        self.keys(table, _PLANT_KEYS, where)
        for key in ("name", "prior", "position", "stem_height"):
            if key not in table:
                raise self.fail(where, f"missing key {key!r}")
        name = self.string(table["name"], where, "name")
        where = f"[[plant]] #{i} ({name}): "
        prior = self.string(table["prior"], where, "prior")
        x, y = self.vector(table["position"], 2, where, "position")
        stem = PlantSpec(
            position=(x, Param(0.0, 0.0)),
            stem_height=self.param(table["stem_height"], where, "stem_height"),
            stem_radius=self.param(table.get("stem_radius", 0.012), where, "stem_radius"),
        )
        if stem.stem_height.low <= 0 or stem.stem_radius.low <= 0:
            raise self.fail(where, "stem_height and stem_radius must be positive")
        try:
            trusses = tuple(self.truss(t, k)
                            for k, t in enumerate(self.tables(table, "truss"), 1))
            for k, truss in enumerate(trusses, 1):
                if truss.model is None:
                    raise self.fail(f"[[truss]] #{k}: ",
                                    "a truss of a row names its model truss ('model'): the "
                                    "neighbours' trusses are their plants' own")
            leaves = tuple(self.leaf(t, k) for k, t in enumerate(self.tables(table, "leaf"), 1))
            scenario = Scenario(name=name, description="", prior=prior, episodes=1, seed=0,
                                plant=stem, trusses=trusses, leaves=leaves, path=self.path)
            self.check_references(scenario)
            self.check_heights(scenario)
        except ScenarioError as error:
            # the plant's own tables are [[plant.truss]] and [[plant.leaf]]
            detail = str(error).removeprefix(f"{self.path}: ").replace("[[", "[[plant.", 1)
            raise ScenarioError(f"{self.path}: {where}{detail}") from None
        return RowPlant(name, prior, self.prior_path(prior, where), scenario, y)

    def prior_path(self, prior: str, where: str) -> Path:
        name = str(self.path.parent / prior) if Path(prior).suffix == ".ttl" else prior
        try:
            return plant_model_path(name)
        except InputError as error:
            raise self.fail(where, f"key 'prior': {error}") from error

    def generated(self, table: Mapping[str, Any], seed: int) -> tuple[RowPlant, ...]:
        where = "[row]: "
        count = self.integer(table["count"], where, "count")
        if count < 1:
            raise self.fail(where, "key 'count' must be at least 1")
        raw = table["scenarios"]
        names = raw if isinstance(raw, list) else [raw]
        if not names:
            raise self.fail(where, "key 'scenarios' must name at least one scenario")
        drawn_from = []
        for name in names:
            text = self.string(name, where, "scenarios")
            local = self.path.parent / text
            try:
                drawn_from.append(load_scenario(local if local.is_file() else
                                                find_scenario(text)))
            except ScenarioError as error:
                raise self.fail(where, f"key 'scenarios': {error}") from None
        rng = np.random.default_rng(seed)
        width = len(str(count))
        plants = []
        for k in range(count):
            source = drawn_from[int(rng.integers(len(drawn_from)))]
            assert source.prior_path is not None
            scenario = replace(
                source, trusses=tuple(t for t in source.trusses if t.model is not None),
                plant=replace(source.plant, position=(source.plant.position[0], Param(0, 0))))
            plants.append(RowPlant(f"plant{k + 1:0{width}d}", source.prior,
                                   source.prior_path, scenario, None))
        return tuple(plants)
