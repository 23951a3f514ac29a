"""Scenario files: the ground truth of the mock-up plant, per situation of the paper.

A scenario is a TOML file in the format of DESIGN §6. Every number may be a fixed value or a
``[low, high]`` range, sampled uniformly per episode from ``numpy.random.default_rng(seed + i)``;
a vector (``position``, ``size``...) is a list whose elements are values or ranges. Positions are
metres in the robot base frame; heights are metres above the stem base (z = 0).

Keys beyond the minimal form of DESIGN §6 (all optional):

``[plant]``
    ``stem_radius`` — radius of the stem pole (m, default 0.012).
``[[truss]]``
    ``above = "truss1"`` with ``spacing = [0.19, 0.27]`` — instead of ``height``: the height is
    the height of that truss plus the sampled spacing (negative spacing hangs it below), which
    keeps greenhouse-like inter-truss distances. ``above`` may be a list of names, of which one is
    chosen uniformly per episode (an extra truss "close to one of the trusses").
    ``tomatoes = [6, 10]`` — number of tomatoes (integer value or inclusive range, default 6–10).
    ``radius = [0.02, 0.035]`` — tomato radius range (m, default 0.02–0.035).
    For an extra truss (no ``model``), ``position = [x, y]`` places its centre and ``azimuth``
    only turns its tomatoes (0: the rachis points towards the robot).
``[[leaf]]``
    ``occludes = "truss1"`` hangs a leaf in front of that truss, facing the robot. ``occludes``
    may be a list with ``choose = n``: n distinct trusses of the list are drawn per episode and
    each gets a leaf ("two random trusses hidden"). Shape keys: ``size = [w, h]`` (m, default
    ``[[0.20, 0.24], [0.24, 0.30]]``), ``distance`` in front of the truss centre (m, default
    ``[0.10, 0.13]``), ``offset = [lateral, vertical]`` (m, default ±1 cm each).
    Instead of ``occludes``: ``center = [x, y, z]``, ``size``, ``yaw`` (rad: the direction the
    plate's face points to, about z; ``pi`` faces a robot that stands at -x of the leaf).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from reasoner.errors import InputError, ScenarioError
from sim.episode import (
    Episode,
    LeafInstance,
    TrussInstance,
    leaf_in_front,
    stem_truss_center,
    truss_tomatoes,
)

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"

_TOP_KEYS = {"name", "description", "prior", "episodes", "seed", "plant", "truss", "leaf"}
_PLANT_KEYS = {"position", "stem_height", "stem_radius"}
_TRUSS_KEYS = {"model", "height", "above", "spacing", "azimuth", "position", "tomatoes", "radius"}
_LEAF_KEYS = {"occludes", "choose", "size", "distance", "offset", "center", "yaw"}


@dataclass(frozen=True)
class Param:
    """A number that is fixed (``low == high``) or sampled uniformly from ``[low, high]``."""

    low: float
    high: float

    @property
    def fixed(self) -> bool:
        """True if the value does not vary between episodes."""
        return self.low == self.high

    def sample(self, rng: np.random.Generator) -> float:
        """One value; a fixed value draws nothing from ``rng``."""
        return self.low if self.fixed else float(rng.uniform(self.low, self.high))


@dataclass(frozen=True)
class IntParam:
    """An integer that is fixed or sampled uniformly from the inclusive ``[low, high]``."""

    low: int
    high: int

    def sample(self, rng: np.random.Generator) -> int:
        """One value; a fixed value draws nothing from ``rng``."""
        return self.low if self.low == self.high else int(rng.integers(self.low, self.high + 1))


@dataclass(frozen=True)
class PlantSpec:
    """The ``[plant]`` table: stem base position (robot frame) and stem size."""

    position: tuple[Param, Param]
    stem_height: Param
    stem_radius: Param = Param(0.012, 0.012)


@dataclass(frozen=True)
class TrussSpec:
    """One ``[[truss]]`` table, unsampled.

    Exactly one of ``height`` and (``above``, ``spacing``) is set; ``position`` is set exactly
    for extra trusses (``model`` None).
    """

    model: str | None
    height: Param | None
    above: tuple[str, ...]
    spacing: Param | None
    azimuth: Param
    position: tuple[Param, Param] | None
    tomatoes: IntParam
    radius: Param


@dataclass(frozen=True)
class LeafSpec:
    """One ``[[leaf]]`` table, unsampled: in front of trusses, or at an explicit pose."""

    occludes: tuple[str, ...]
    choose: int
    size: tuple[Param, Param]
    distance: Param
    offset: tuple[Param, Param]
    center: tuple[Param, Param, Param] | None
    yaw: Param


@dataclass(frozen=True)
class Scenario:
    """A parsed, validated scenario file; :meth:`episode` samples concrete episodes."""

    name: str
    description: str
    prior: str
    episodes: int
    seed: int
    plant: PlantSpec
    trusses: tuple[TrussSpec, ...]
    leaves: tuple[LeafSpec, ...]
    path: Path | None = None
    prior_path: Path | None = field(default=None, compare=False)

    def model_names(self) -> set[str]:
        """Every model-truss name this scenario refers to."""
        names = {t.model for t in self.trusses if t.model is not None}
        for truss in self.trusses:
            names.update(truss.above)
        for leaf in self.leaves:
            names.update(leaf.occludes)
        return names

    def episode(self, index: int, seed: int | None = None) -> Episode:
        """Sample episode ``index`` from ``seed + index`` (the scenario's seed by default)."""
        base = self.seed if seed is None else seed
        return _sample(self, index, base + index)


def load_scenario(path: str | Path, *, check_prior: bool = True) -> Scenario:
    """Parse and validate a scenario TOML file.

    Args:
        path: the file.
        check_prior: resolve ``prior`` to a plant model file (a shipped name, or a path relative
            to the scenario file); off only for tools that do not need the model.

    Raises:
        ScenarioError: naming the file and the key (or line) that is wrong.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ScenarioError(f"{path}: cannot read scenario file: {error.strerror}") from error
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"{path}: TOML syntax error: {error}") from error
    scenario = _Parser(path).scenario(data)
    if check_prior:
        prior = Path(scenario.prior)
        name = str(path.parent / prior) if prior.suffix == ".ttl" else scenario.prior
        try:
            resolved = _plant_model_path(name)
        except InputError as error:
            raise ScenarioError(f"{path}: key 'prior': {error}") from error
        scenario = replace(scenario, prior_path=resolved)
    return scenario


def check_against_model(scenario: Scenario, truss_names: Iterable[str]) -> None:
    """Check that every truss name the scenario uses exists in the plant model.

    Args:
        scenario: a loaded scenario.
        truss_names: local names of the model's trusses (``truss1``...), from the world model.

    Raises:
        ScenarioError: naming the file, the table and the unknown name.
    """
    known = set(truss_names)
    where = scenario.path or scenario.name
    listing = ", ".join(sorted(known)) or "none"
    for i, truss in enumerate(scenario.trusses, start=1):
        for key, names in (("model", (truss.model,) if truss.model else ()),
                           ("above", truss.above)):
            for name in names:
                if name not in known:
                    raise ScenarioError(
                        f"{where}: [[truss]] #{i}: {key} = {name!r} is not a truss of plant "
                        f"model {scenario.prior!r} (its trusses: {listing})")
    for i, leaf in enumerate(scenario.leaves, start=1):
        for name in leaf.occludes:
            if name not in known:
                raise ScenarioError(
                    f"{where}: [[leaf]] #{i}: occludes = {name!r} is not a truss of plant "
                    f"model {scenario.prior!r} (its trusses: {listing})")


def shipped_scenarios() -> list[Path]:
    """The scenario files that ship with hypograph, sorted by name."""
    return sorted(SCENARIO_DIR.glob("*.toml"))


def find_scenario(name_or_path: str | Path) -> Path:
    """A scenario file by path, by file stem (``situation_2_1``) or by scenario name (``2.1``).

    Raises:
        ScenarioError: if there is no such file or shipped scenario.
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    text = str(name_or_path)
    for candidate in shipped_scenarios():
        if candidate.stem == text or candidate.name == text \
                or candidate.stem == "situation_" + text.replace(".", "_"):
            return candidate
    known = ", ".join(p.stem for p in shipped_scenarios()) or "none"
    raise ScenarioError(f"no scenario file or shipped scenario {text!r} (shipped: {known})")


def _plant_model_path(name: str) -> Path:
    from reasoner.resources import plant_model_path

    return plant_model_path(name)


class _Parser:
    """Turns the TOML dict into specs, with errors that name the file and key."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, where: str, message: str) -> ScenarioError:
        return ScenarioError(f"{self.path}: {where}{message}")

    def scenario(self, data: Mapping[str, Any]) -> Scenario:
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
        episodes = self.integer(data["episodes"], "", "episodes")
        seed = self.integer(data["seed"], "", "seed")
        if episodes < 1:
            raise self.fail("", "key 'episodes' must be at least 1")
        if seed < 0:
            raise self.fail("", "key 'seed' must not be negative")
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

    def leaf(self, table: Mapping[str, Any], i: int) -> LeafSpec:
        where = f"[[leaf]] #{i}: "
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
        return value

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


def _sample(scenario: Scenario, index: int, seed: int) -> Episode:
    rng = np.random.default_rng(seed)
    plant = scenario.plant
    stem = (plant.position[0].sample(rng), plant.position[1].sample(rng))
    stem_height = plant.stem_height.sample(rng)
    stem_radius = plant.stem_radius.sample(rng)
    raw = []
    for truss in scenario.trusses:
        ref = truss.above[int(rng.integers(len(truss.above)))] if truss.above else None
        base = truss.height.sample(rng) if truss.height is not None else None
        spacing = truss.spacing.sample(rng) if truss.spacing is not None else 0.0
        azimuth = truss.azimuth.sample(rng)
        xy = (truss.position[0].sample(rng), truss.position[1].sample(rng)) \
            if truss.position is not None else None
        raw.append((ref, base, spacing, azimuth, xy, truss.tomatoes.sample(rng)))
    by_model = {t.model: i for i, t in enumerate(scenario.trusses) if t.model is not None}
    heights: dict[int, float] = {}

    def height(i: int) -> float:
        if i not in heights:
            ref, base, spacing, *_ = raw[i]
            heights[i] = base if base is not None else height(by_model[str(ref)]) + spacing
        return heights[i]

    trusses = []
    for i, truss in enumerate(scenario.trusses):
        _, _, _, azimuth, xy, count = raw[i]
        z = height(i)
        if xy is None:
            center = stem_truss_center(stem, z, azimuth)
            outward = math.atan2(center[1] - stem[1], center[0] - stem[0])
        else:
            center = (xy[0], xy[1], z)
            outward = math.atan2(-xy[1], -xy[0]) + azimuth
        tomatoes = truss_tomatoes(rng, center, outward, count,
                                  (truss.radius.low, truss.radius.high))
        trusses.append(TrussInstance(truss.model, center, z, azimuth if xy is None else None,
                                     tomatoes))
    leaves: list[LeafInstance] = []
    for leaf in scenario.leaves:
        if leaf.center is not None:
            size = (leaf.size[0].sample(rng), leaf.size[1].sample(rng))
            center = (leaf.center[0].sample(rng), leaf.center[1].sample(rng),
                      leaf.center[2].sample(rng))
            leaves.append(LeafInstance(center, size, leaf.yaw.sample(rng)))
            continue
        chosen = rng.choice(len(leaf.occludes), size=leaf.choose, replace=False)
        for k in sorted(int(c) for c in chosen):
            leaves.append(leaf_in_front(
                trusses[by_model[leaf.occludes[k]]],
                size=(leaf.size[0].sample(rng), leaf.size[1].sample(rng)),
                distance=leaf.distance.sample(rng),
                lateral=leaf.offset[0].sample(rng),
                vertical=leaf.offset[1].sample(rng),
            ))
    return Episode(
        scenario=scenario.name,
        index=index,
        seed=seed,
        prior=scenario.prior,
        stem_position=stem,
        stem_height=stem_height,
        trusses=tuple(trusses),
        leaves=tuple(leaves),
        stem_radius=stem_radius,
    )
