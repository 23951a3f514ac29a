"""Bad input gets a clear error naming what is wrong, and leaves the store unchanged."""

from __future__ import annotations

import math

import pyoxigraph as ox
import pytest

from reasoner.errors import InputError, MeasurementError, QueryError, StoreError, ValidationError
from reasoner.records import DetectionRecord, ExecutionRecord
from reasoner.world_model import WorldModel
from tests.conftest import DATA

SKILL_A = ox.NamedNode("https://w3id.org/hypograph/skill/a")


def _snapshot(wm: WorldModel) -> bytes:
    return wm.dump(ox.RdfFormat.N_QUADS)


def test_turtle_syntax_error_names_file_and_line(wm: WorldModel) -> None:
    before = _snapshot(wm)
    with pytest.raises(InputError, match=r"bad_syntax\.ttl.*line 27"):
        wm.load_plant(DATA / "bad_syntax.ttl")
    assert _snapshot(wm) == before


@pytest.mark.parametrize(("file", "expected"), [
    ("truss_without_range.ttl", r"node :truss2.*height range on the stem"),
    ("negative_spread.ttl", r"node :truss1OnStem, property hg:spread: .*non-negative"),
])
def test_shacl_violation_names_node_property_and_message(wm: WorldModel, file: str, expected: str) -> None:
    before = _snapshot(wm)
    with pytest.raises(ValidationError, match=expected) as caught:
        wm.load_plant(DATA / file)
    assert len(caught.value.violations) == 1
    assert _snapshot(wm) == before


def test_unknown_plant_and_unknown_model(wm: WorldModel) -> None:
    with pytest.raises(InputError, match=r"unknown plant 'nope' \(loaded plants: none\)"):
        wm.start_task("nope")
    with pytest.raises(InputError, match=r"unknown plant model 'seven_truss'.*three_truss"):
        wm.load_plant("seven_truss")


@pytest.mark.parametrize("position", [(math.nan, 0.0, 0.5), (0.9, math.inf, 0.5), (40.0, 0.0, 0.5)])
def test_bad_measurement_is_rejected_and_nothing_is_written(
    wm: WorldModel, position: tuple[float, float, float]
) -> None:
    plant = wm.load_plant("three_truss")
    task = wm.start_task(plant)
    before = _snapshot(wm)
    record = ExecutionRecord(skill=SKILL_A, detections=[DetectionRecord((0.9, 0.0, 0.5), 0.02, 7),
                                                        DetectionRecord(position, 0.02, 7)])
    with pytest.raises(MeasurementError, match=r"detection .* (not a finite|outside)"):
        wm.write_execution(task, record)
    assert _snapshot(wm) == before
    assert wm.detections(task) == []


def test_sparql_syntax_error_is_a_query_error(wm: WorldModel) -> None:
    with pytest.raises(QueryError, match=r"(?i)syntax|rejected"):
        wm.select("SELECT ?x WHERE { ?x ?y }")


def test_endpoint_that_does_not_answer() -> None:
    with pytest.raises(StoreError, match=r"endpoint http://127\.0\.0\.1:9 does not answer"):
        WorldModel(endpoint="http://127.0.0.1:9")


def test_store_that_cannot_be_opened(tmp_path) -> None:  # type: ignore[no-untyped-def]
    blocker = tmp_path / "file"
    blocker.write_text("not a store")
    with pytest.raises(StoreError, match="cannot open store"):
        WorldModel(path=blocker)
