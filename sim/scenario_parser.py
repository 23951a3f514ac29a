"""Validation of scenario files: from the TOML dict to a :class:`sim.scenario_spec.Scenario`.

Every check names the file, the table (``[[truss]] #2``) and the key, so a user can fix the file
from the message alone. The format itself is documented in :mod:`sim.scenario`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from reasoner.errors import ScenarioError
from sim.scenario_spec import IntParam, LeafSpec, Param, PlantSpec, Scenario, TrussSpec

_TOP_KEYS = {"name", "description", "prior", "episodes", "seed", "plant", "truss", "leaf"}
_PLANT_KEYS = {"position", "stem_height", "stem_radius"}
_TRUSS_KEYS = {"model", "height", "above", "spacing", "azimuth", "position", "tomatoes", "radius"}
_LEAF_KEYS = {"occludes", "choose", "size", "distance", "offset", "center", "yaw"}


class ScenarioParser:
    """Turns the dict of a parsed TOML file into a :class:`Scenario`, or fails naming the key.

    Args:
        path: the file the dict came from, for the error messages.
    """

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, where: str, message: str) -> ScenarioError:
        """The error to raise, prefixed with the file and the table."""
        return ScenarioError(f"{self.path}: {where}{message}")

    def scenario(self, data: Mapping[str, Any]) -> Scenario:
        """Validate the whole file and build its :class:`Scenario` (no prior resolved yet)."""
        self.keys(data, _TOP_KEYS, "")
        for key in ("name", "prior", "episodes", "seed", "plant"):
            if key not in data:
                raise self.fail("", f"missing key {key!r}")
        plant_data = data["plant"]
        if not isinstance(plant_data, dict):
            raise self.fail("", "'plant' must be a table ([plant])")
        plant = self.plant(plant_data)
        trusses = tuple(self.truss(t, i) for i, t in enumerate(self.tables(data, "truss"), 1))
        leaves = tuple(self.leaf(t, i) for i, t in enumerate(self.tables(data, "leaf"), 1))
        episodes, seed = self.episodes_and_seed(data)
        scenario = Scenario(
            name=self.string(data["name"], "", "name"),
            description=self.string(data.get("description", ""), "", "description"),
            prior=self.string(data["prior"], "", "prior"),
            episodes=episodes,
            seed=seed,
            plant=plant,
            trusses=trusses,
            leaves=leaves,
            path=self.path,
        )
        self.check_references(scenario)
        self.check_heights(scenario)
        return scenario

    def episodes_and_seed(self, data: Mapping[str, Any]) -> tuple[int, int]:
        """The top-level ``episodes`` (at least 1) and ``seed`` (not negative)."""
        episodes = self.integer(data["episodes"], "", "episodes")
        seed = self.integer(data["seed"], "", "seed")
        if episodes < 1:
            raise self.fail("", "key 'episodes' must be at least 1")
        if seed < 0:
            raise self.fail("", "key 'seed' must not be negative")
        return episodes, seed

    def tables(self, data: Mapping[str, Any], key: str) -> list[dict[str, Any]]:
        tables = data.get(key, [])
        if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
            raise self.fail("", f"'{key}' must be an array of tables ([[{key}]])")
        return tables

    def keys(self, table: Mapping[str, Any], allowed: set[str], where: str) -> None:
        for key in table:
            if key not in allowed:
                known = ", ".join(sorted(allowed))
                raise self.fail(where, f"unknown key {key!r} (known keys: {known})")

    def plant(self, table: Mapping[str, Any]) -> PlantSpec:
        where = "[plant]: "
        self.keys(table, _PLANT_KEYS, where)
        for key in ("position", "stem_height"):
            if key not in table:
                raise self.fail(where, f"missing key {key!r}")
        x, y = self.vector(table["position"], 2, where, "position")
        spec = PlantSpec(
            position=(x, y),
            stem_height=self.param(table["stem_height"], where, "stem_height"),
            stem_radius=self.param(table.get("stem_radius", 0.012), where, "stem_radius"),
        )
        if spec.stem_height.low <= 0 or spec.stem_radius.low <= 0:
            raise self.fail(where, "stem_height and stem_radius must be positive")
        return spec

    def truss(self, table: Mapping[str, Any], i: int) -> TrussSpec:
        where = f"[[truss]] #{i}: "
        self.keys(table, _TRUSS_KEYS, where)
        model = self.string(table["model"], where, "model") if "model" in table else None
        has_height = "height" in table
        has_above = "above" in table or "spacing" in table
        if has_height == has_above:
            raise self.fail(where, "give either 'height' or both 'above' and 'spacing'")
        if has_above and not ("above" in table and "spacing" in table):
            raise self.fail(where, "'above' and 'spacing' go together")
        above: tuple[str, ...] = ()
        if "above" in table:
            raw = table["above"]
            names = raw if isinstance(raw, list) else [raw]
            above = tuple(self.string(n, where, "above") for n in names)
            if not above:
                raise self.fail(where, "'above' must name at least one truss")
        position = None
        if model is None:
            if "position" not in table:
                raise self.fail(where, "an extra truss (no 'model') needs 'position = [x, y]'")
            position = self.vector(table["position"], 2, where, "position")
        elif "position" in table:
            raise self.fail(where, "'position' is only for an extra truss (without 'model'); "
                                   "a model truss is placed by height and azimuth")
        radius = self.param(table.get("radius", [0.02, 0.035]), where, "radius")
        if radius.low <= 0:
            raise self.fail(where, "key 'radius' must be positive")
        count = self.int_param(table.get("tomatoes", [6, 10]), where, "tomatoes")
        if count.low < 1:
            raise self.fail(where, "key 'tomatoes' must be at least 1")
        return TrussSpec(
            model=model,
            height=self.param(table["height"], where, "height") if has_height else None,
            above=above,
            spacing=self.param(table["spacing"], where, "spacing") if "spacing" in table
            else None,
            azimuth=self.param(table.get("azimuth", 0.0), where, "azimuth"),
            position=position,  # type: ignore[arg-type]
            tomatoes=count,
            radius=radius,
        )

    def leaf(self, table: Mapping[str, Any], i: int, array: str = "[[leaf]]") -> LeafSpec:
        where = f"{array} #{i}: "
        self.keys(table, _LEAF_KEYS, where)
        if ("occludes" in table) == ("center" in table):
            raise self.fail(where, "give either 'occludes' or 'center'")
        occludes: tuple[str, ...] = ()
        center = None
        choose = 0
        if "occludes" in table:
            raw = table["occludes"]
            names = raw if isinstance(raw, list) else [raw]
            occludes = tuple(self.string(n, where, "occludes") for n in names)
            if len(set(occludes)) != len(occludes) or not occludes:
                raise self.fail(where, "'occludes' must name distinct trusses")
            choose = self.integer(table.get("choose", len(occludes)), where, "choose")
            if not 1 <= choose <= len(occludes):
                raise self.fail(where, f"'choose' must be between 1 and {len(occludes)}")
            if "yaw" in table:
                raise self.fail(where, "'yaw' is only for a leaf at an explicit 'center'")
        else:
            if "choose" in table or "distance" in table or "offset" in table:
                raise self.fail(where, "'choose', 'distance' and 'offset' go with 'occludes'")
            center = self.vector(table["center"], 3, where, "center")
        w, h = self.vector(table.get("size", [[0.20, 0.24], [0.24, 0.30]]), 2, where, "size")
        if w.low <= 0 or h.low <= 0:
            raise self.fail(where, "key 'size' must be positive")
        lateral, vertical = self.vector(table.get("offset", [[-0.01, 0.01], [-0.01, 0.01]]), 2,
                                        where, "offset")
        return LeafSpec(
            occludes=occludes,
            choose=choose,
            size=(w, h),
            distance=self.param(table.get("distance", [0.10, 0.13]), where, "distance"),
            offset=(lateral, vertical),
            center=center,  # type: ignore[arg-type]
            yaw=self.param(table.get("yaw", 0.0), where, "yaw"),
        )

    def string(self, value: Any, where: str, key: str) -> str:
        if not isinstance(value, str):
            raise self.fail(where, f"key {key!r} must be a string, not {value!r}")
        return value

    def integer(self, value: Any, where: str, key: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(where, f"key {key!r} must be an integer, not {value!r}")
        return int(value)

    def number(self, value: Any, where: str, key: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(where, f"key {key!r} must be a number or [low, high], not {value!r}")
        if not math.isfinite(value):
            raise self.fail(where, f"key {key!r} is not a finite number: {value!r}")
        return float(value)

    def param(self, value: Any, where: str, key: str) -> Param:
        if isinstance(value, list):
            if len(value) != 2:
                raise self.fail(where, f"key {key!r}: a range is [low, high], not {value!r}")
            low, high = (self.number(v, where, key) for v in value)
            if low > high:
                raise self.fail(where, f"key {key!r}: range low {low} > high {high}")
            return Param(low, high)
        number = self.number(value, where, key)
        return Param(number, number)

    def int_param(self, value: Any, where: str, key: str) -> IntParam:
        if isinstance(value, list):
            if len(value) != 2:
                raise self.fail(where, f"key {key!r}: a range is [low, high], not {value!r}")
            low, high = (self.integer(v, where, key) for v in value)
            if low > high:
                raise self.fail(where, f"key {key!r}: range low {low} > high {high}")
            return IntParam(low, high)
        number = self.integer(value, where, key)
        return IntParam(number, number)

    def vector(self, value: Any, size: int, where: str, key: str) -> tuple[Param, ...]:
        if not isinstance(value, list) or len(value) != size:
            raise self.fail(where, f"key {key!r} must be a list of {size} values or ranges")
        return tuple(self.param(v, where, key) for v in value)

    def check_references(self, scenario: Scenario) -> None:
        models = [t.model for t in scenario.trusses if t.model is not None]
        seen: set[str] = set()
        for i, name in enumerate(models, 1):
            if name in seen:
                raise self.fail(f"[[truss]] #{i}: ", f"model {name!r} is realised twice")
            seen.add(name)
        for i, truss in enumerate(scenario.trusses, 1):
            for name in truss.above:
                if name not in seen:
                    raise self.fail(f"[[truss]] #{i}: ",
                                    f"above = {name!r} names no truss of this scenario")
        for i, leaf in enumerate(scenario.leaves, 1):
            for name in leaf.occludes:
                if name not in seen:
                    raise self.fail(f"[[leaf]] #{i}: ",
                                    f"occludes = {name!r} names no truss of this scenario")

    def check_heights(self, scenario: Scenario) -> None:
        # Interval arithmetic over the 'above' chains; also finds cycles.
        by_model = {t.model: t for t in scenario.trusses if t.model is not None}
        bounds: dict[str, tuple[float, float]] = {}

        def interval(truss: TrussSpec, i: int, stack: tuple[str, ...]) -> tuple[float, float]:
            if truss.height is not None:
                return truss.height.low, truss.height.high
            assert truss.spacing is not None
            lows, highs = [], []
            for name in truss.above:
                if name in stack:
                    raise self.fail(f"[[truss]] #{i}: ", f"'above' chain loops through {name!r}")
                if name not in bounds:
                    ref = by_model[name]
                    bounds[name] = interval(ref, scenario.trusses.index(ref) + 1,
                                            (*stack, name))
                lows.append(bounds[name][0])
                highs.append(bounds[name][1])
            return min(lows) + truss.spacing.low, max(highs) + truss.spacing.high

        top = scenario.plant.stem_height.low
        for i, truss in enumerate(scenario.trusses, 1):
            low, high = interval(truss, i, (truss.model,) if truss.model else ())
            key = "height" if truss.height is not None else "above/spacing"
            if low < 0:
                raise self.fail(f"[[truss]] #{i}: ",
                                f"{key} can put the truss below the stem base ({low:.3f} m)")
            if high > top:
                raise self.fail(f"[[truss]] #{i}: ",
                                f"{key} can put the truss above the stem top "
                                f"({high:.3f} m > stem_height {top:.3f} m)")
