"""Scenario files: the ground truth of the mock-up plant, per situation of the paper.

A scenario is a TOML file in the scenario format below. Every number may be a fixed value or a
``[low, high]`` range, sampled uniformly per episode from ``numpy.random.default_rng(seed + i)``;
a vector (``position``, ``size``...) is a list whose elements are values or ranges. Positions are
metres in the robot base frame; heights are metres above the stem base (z = 0). This module finds
and loads the files; :mod:`sim.scenario_parser` validates them into the value types of
:mod:`sim.scenario_spec`, which sample the episodes of :mod:`sim.episode`.

Keys beyond the minimal form (all optional):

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

import tomllib
from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path
from typing import Any

from reasoner.errors import InputError, ScenarioError
from reasoner.resources import plant_model_path
from sim.scenario_parser import ScenarioParser
from sim.scenario_spec import Scenario

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"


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
    scenario = ScenarioParser(path).scenario(read_toml(path))
    return resolve_prior(scenario, path) if check_prior else scenario


def read_toml(path: Path) -> dict[str, Any]:
    """The TOML table of a scenario file, or a ScenarioError naming the file and the line."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ScenarioError(f"{path}: cannot read scenario file: {error.strerror}") from error
    except UnicodeDecodeError as error:
        raise ScenarioError(f"{path}: not a text file (a scenario is UTF-8 TOML): byte "
                            f"{error.start} is {error.object[error.start]:#04x}") from error
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"{path}: TOML syntax error: {error}") from error


def resolve_prior(scenario: Scenario, path: Path) -> Scenario:
    """``scenario`` with its ``prior`` resolved to a plant model file (a shipped name, or a path
    relative to the scenario file ``path``)."""
    prior = Path(scenario.prior)
    name = str(path.parent / prior) if prior.suffix == ".ttl" else scenario.prior
    try:
        resolved = plant_model_path(name)
    except InputError as error:
        raise ScenarioError(f"{path}: key 'prior': {error}") from error
    return replace(scenario, prior_path=resolved)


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
