"""A plant model that passed its check is not checked again in the same process, unless its
content, the shapes or the rules changed: the episodes of an experiment, each with a fresh
world model, load the same few models hundreds of times."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from reasoner import validation
from reasoner.errors import ValidationError
from reasoner.resources import ontology_dir, rules_dir
from reasoner.world_model import WorldModel
from tests.conftest import DATA

VALID = DATA / "byte_order_mark.ttl"
SECOND_ZMAX = ":truss2AboveTruss1 hg:zMax 0.30 .\n"  # breaks a shape


@pytest.fixture
def checks(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """One entry per plant model checked (shapes and coherence) from here on."""
    seen: list[int] = []
    check: Callable[..., tuple[list[str], list[str]]] = validation.model_violations

    def counted(*args: object, **kwargs: object) -> tuple[list[str], list[str]]:
        seen.append(1)
        return check(*args, **kwargs)

    monkeypatch.setattr(validation, "model_violations", counted)
    return seen


def _model(folder: Path, extra: str = "") -> Path:
    """A valid model whose content no other test loads (its folder's name is in a comment)."""
    path = folder / "p.ttl"
    path.write_text(VALID.read_text(encoding="utf-8-sig") + f"# {folder}\n" + extra)
    return path


def test_a_model_is_checked_once_for_many_fresh_world_models(
        tmp_path: Path, checks: list[int]) -> None:
    path = _model(tmp_path)
    trusses = [[t.rank for t in wm.trusses(wm.load_plant(path))]
               for wm in (WorldModel(), WorldModel(), WorldModel())]
    assert trusses == [[1, 2, 3]] * 3
    assert len(checks) == 1


def test_an_edited_model_is_checked_again(tmp_path: Path, checks: list[int]) -> None:
    path = _model(tmp_path)
    WorldModel().load_plant(path)
    _model(tmp_path, SECOND_ZMAX)
    with pytest.raises(ValidationError, match="hg:zMax must be one finite number"):
        WorldModel().load_plant(path)
    assert len(checks) == 2


def test_a_model_that_failed_is_checked_at_every_load(tmp_path: Path, checks: list[int]) -> None:
    path = _model(tmp_path, SECOND_ZMAX)
    for _ in range(2):
        with pytest.raises(ValidationError, match="hg:zMax must be one finite number"):
            WorldModel().load_plant(path)
    assert len(checks) == 2


def test_other_shapes_or_other_rules_check_the_model_again(
        tmp_path: Path, checks: list[int], monkeypatch: pytest.MonkeyPatch) -> None:
    path = _model(tmp_path)
    WorldModel().load_plant(path)
    rules = shutil.copytree(rules_dir(), tmp_path / "rules")
    monkeypatch.setenv("HYPOGRAPH_RULES", str(rules))
    WorldModel().load_plant(path)
    ontology = shutil.copytree(ontology_dir(), tmp_path / "ontology")
    with (ontology / "shapes.ttl").open("a") as shapes:
        shapes.write("# edited\n")
    monkeypatch.setattr(validation, "ontology_dir", lambda: ontology)
    WorldModel().load_plant(path)
    assert len(checks) == 3
