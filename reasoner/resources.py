"""Where the data files (ontology, plant models, rules, queries, example queries) live.

Data is found relative to the code, never relative to the current directory. In a source checkout
(or an editable install) ``ontology/``, ``rules/`` and ``examples/`` sit beside the packages; in a
wheel they are installed under ``reasoner/_data/``. The environment variable ``HYPOGRAPH_RULES`` names another
folder of rule files to use instead (read at each call: ``tools/rule_mutation.py`` runs the tests
on mutated copies of ``rules/`` this way).
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

from reasoner.errors import InputError

_PACKAGE = Path(__file__).resolve().parent


@cache
def _data_root(name: str) -> Path:
    for candidate in (_PACKAGE / "_data" / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"hypograph data folder {name!r} is missing from the installation")


def ontology_dir() -> Path:
    """The folder of the ontology Turtle files."""
    return _data_root("ontology")


def rules_dir() -> Path:
    """The folder of the clingo rule files: ``$HYPOGRAPH_RULES`` if set, else the shipped one."""
    override = os.environ.get("HYPOGRAPH_RULES")
    return Path(override) if override else _data_root("rules")


def rule_file(name: str) -> Path:
    """The path of rule file ``name`` (with or without ``.lp``) in :func:`rules_dir`."""
    return _rule_file(rules_dir(), name)


@cache
def _rule_file(folder: Path, name: str) -> Path:
    path = folder / (name if name.endswith(".lp") else f"{name}.lp")
    if not path.is_file():
        raise InputError(f"no rule file {path.name!r} in {folder}")
    return path


def queries_dir() -> Path:
    """The folder of the SPARQL queries run by the :mod:`reasoner.world_model` package."""
    return _PACKAGE / "world_model" / "queries"


def example_queries() -> dict[str, Path]:
    """The example queries a user runs with ``hypograph query --example NAME``, by name."""
    return {p.stem: p for p in sorted(_data_root("examples").glob("*.rq"))}


def example_query(name: str) -> Path:
    """The example query ``name`` (with or without ``.rq``).

    Raises:
        InputError: if there is no such example, listing the ones there are.
    """
    examples = example_queries()
    path = examples.get(name.removesuffix(".rq"))
    if path is None:
        known = ", ".join(examples) or "none"
        raise InputError(f"no example query {name!r} (the examples: {known})")
    return path


def plant_models() -> dict[str, Path]:
    """The shipped plant models, by name (file stem)."""
    return {p.stem: p for p in sorted((ontology_dir() / "plants").glob("*.ttl"))}


def plant_model_path(name_or_path: str | Path) -> Path:
    """Resolve a prior name (``three_truss``) or a path to a plant-model Turtle file.

    Raises:
        InputError: if neither a shipped model nor an existing file has that name.
    """
    path = Path(name_or_path)
    if path.suffix == ".ttl" and path.is_file():
        return path
    models = plant_models()
    if str(name_or_path) in models:
        return models[str(name_or_path)]
    known = ", ".join(models) or "none"
    raise InputError(f"unknown plant model {str(name_or_path)!r} (shipped models: {known})")
