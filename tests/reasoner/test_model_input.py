"""A plant model is coherent before it is loaded: validate, load and load_plant refuse a bad one.

Each row is a model file in ``tests/data/``, how many violations ``hypograph validate`` lists and
the first of them, exactly. ``hypograph load`` prints that line after the file name and the
count, on one line, exits 1 and leaves the store as it was; ``WorldModel.load_plant`` raises the
same message.
"""

from __future__ import annotations

import gc
from pathlib import Path

import pyoxigraph as ox
import pytest

from reasoner.cli import main
from reasoner.errors import ValidationError
from reasoner.resources import plant_models
from reasoner.validation import coherence_violations, parse_turtle, validate_file
from reasoner.vocabulary import plant_base
from reasoner.world_model import WorldModel
from tests.conftest import DATA

CASES = [
    pytest.param("duplicate_rank.ttl", 2,
                 "node :truss3, property hg:rank: rank 2 is also the rank of :truss2: each truss "
                 "of a plant has its own rank", id="two trusses with the same rank"),
    pytest.param("negative_spacing.ttl", 1,
                 "node :truss2AboveTruss1, property hg:zMin: a spacing between two trusses must "
                 "be positive: its hg:target hangs above its hg:source (value -0.1)",
                 id="negative spacing"),
    pytest.param("contradicting_spacing.ttl", 2,
                 "node :truss3: no height in its window 0.66-0.98 m is 0.90-0.95 m above any "
                 "height of :truss2 in its window 0.48-0.72 m (spacing :truss3AboveTruss2)",
                 id="spacing that contradicts the windows"),
    pytest.param("rank_gap.ttl", 2,
                 "node :truss7, property hg:rank: rank 7, but no truss of the plant has rank 6: "
                 "ranks are 1, 2, 3, ... from the bottom, without gaps",
                 id="ranks 1 2 7 and a spacing that skips ranks"),
    pytest.param("absolute_iris.ttl", 1,
                 "no tom:Plant :plant and no truss under the plant's base IRI "
                 "<https://w3id.org/hypograph/plant/absolute_iris/>: the model's IRIs are "
                 "absolute (e.g. <http://example.org/plant/plant>); write them relative to the "
                 "file (@prefix : <> .)", id="absolute IRIs"),
    pytest.param("empty.ttl", 1,
                 "no triples: an empty plant model (it needs a :plant with its frame, stem, "
                 "trusses and leaf deck; see the README, 'Writing a plant model')",
                 id="empty file"),
    pytest.param("prefixes_only.ttl", 1,
                 "no triples: an empty plant model (it needs a :plant with its frame, stem, "
                 "trusses and leaf deck; see the README, 'Writing a plant model')",
                 id="only prefixes"),
    pytest.param("inf_height.ttl", 1,
                 'node :truss3OnStem, property hg:zMax: hg:zMax must be one finite number '
                 '(metres) (value "INF"^^xsd:double)', id="INF height"),
    pytest.param("nan_height.ttl", 1,
                 'node :truss3OnStem, property hg:zMin: NaN is not a number: every length must '
                 'be a finite number (metres) (value "NaN"^^xsd:double)', id="NaN height"),
]
SECOND_LINES = {
    "duplicate_rank.ttl": "node :truss3AboveTruss2, property hg:target: a spacing links a truss "
                          "to the next one above, but its hg:source :truss2 has rank 2 and its "
                          "hg:target :truss3 rank 2, not 3",
    "contradicting_spacing.ttl": "node :truss3: no height in its window 0.66-0.98 m is "
                                 "1.08-1.23 m above any height of :truss1 in its window "
                                 "0.30-0.45 m (the spacings from :truss1 up to :truss3)",
    "rank_gap.ttl": "node :truss7AboveTruss2, property hg:target: a spacing links a truss to the "
                    "next one above, but its hg:source :truss2 has rank 2 and its hg:target "
                    ":truss7 rank 7, not 3",
}


def _quads(path: Path) -> set[ox.Quad]:
    with WorldModel(path=path) as wm:
        quads = set(ox.parse(wm.dump(ox.RdfFormat.N_QUADS), format=ox.RdfFormat.N_QUADS))
    del wm
    gc.collect()  # the store's lock goes with the last reference to it
    return quads


@pytest.fixture
def store(tmp_path: Path) -> Path:
    """An on-disk store with the three-truss plant loaded."""
    path = tmp_path / "store"
    with WorldModel(path=path) as wm:
        wm.load_plant("three_truss")
    del wm
    gc.collect()
    return path


@pytest.mark.parametrize(("file", "count", "first"), CASES)
def test_validate_lists_the_violations(
    file: str, count: int, first: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = DATA / file
    assert main(["validate", "--no-owl", str(path)]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines[:2] == [f"{path}: {count} violation(s)", f"  {first}"]
    assert len(lines) == 1 + count
    if file in SECOND_LINES:
        assert lines[2] == f"  {SECOND_LINES[file]}"


@pytest.mark.parametrize(("file", "count", "first"), CASES)
def test_load_refuses_in_one_line_and_changes_nothing(
    file: str, count: int, first: str, store: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = DATA / file
    before = _quads(store)
    assert main(["load", str(path), "--store", str(store)]) == 1
    captured = capsys.readouterr()
    assert captured.err == f"hypograph: error: {path}: {count} violation(s), first: {first}\n"
    assert captured.out == ""
    assert _quads(store) == before


@pytest.mark.parametrize(("file", "count", "first"), CASES)
def test_load_plant_raises_naming_file_and_node(file: str, count: int, first: str) -> None:
    wm = WorldModel()
    before = wm.dump(ox.RdfFormat.N_QUADS)
    with pytest.raises(ValidationError) as caught:
        wm.load_plant(DATA / file)
    assert str(caught.value) == f"{DATA / file}: {count} violation(s), first: {first}"
    assert caught.value.violations[0] == first and len(caught.value.violations) == count
    assert wm.dump(ox.RdfFormat.N_QUADS) == before
    assert wm.plants() == []


def test_a_byte_order_mark_is_valid_utf8_turtle(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = DATA / "byte_order_mark.ttl"
    assert path.read_bytes().startswith(b"\xef\xbb\xbf")
    assert main(["validate", "--no-owl", str(path)]) == 0
    assert capsys.readouterr().out == f"{path}: valid (syntax, shacl, coherence)\n"
    assert main(["load", str(path), "--store", str(tmp_path / "wm")]) == 0
    assert capsys.readouterr().out == f"loaded plant 'byte_order_mark' from {path}\n"
    wm = WorldModel()
    assert [t.rank for t in wm.trusses(wm.load_plant(path))] == [1, 2, 3]


MODELS = [*plant_models().values(), DATA / "five_truss.ttl", DATA / "cherry_truss.ttl"]


@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.name)
def test_shipped_and_guide_models_stay_valid_and_coherent(path: Path) -> None:
    report = validate_file(path, base_iri=plant_base(path.stem), owl=False)
    assert report.violations == [] and report.checks == ["syntax", "shacl", "coherence"]
    assert coherence_violations(parse_turtle(path, plant_base("x")), plant_base("x")) == []


@pytest.mark.parametrize(("change", "first"), [
    pytest.param(":truss2AboveTruss1 hg:zMax 0.30 .", "node :truss2AboveTruss1, property "
                 "hg:zMax: hg:zMax must be one finite number (metres)",
                 id="a spacing with two upper bounds"),
    pytest.param(":truss2AboveTruss1b a hg:GeometricConnection ; hg:source :truss1 ; "
                 "hg:target :truss2 ; hg:expressedIn :plantFrame ; hg:zMin 0.1 ; hg:zMax 0.2 .",
                 "node :truss2AboveTruss1b: its hg:source :truss1 has another spacing to a truss "
                 "above, :truss2AboveTruss1: one truss hangs next above each",
                 id="two spacings from one truss"),
    pytest.param(":truss4AboveTruss3 a hg:GeometricConnection ; hg:source :truss3 ; "
                 "hg:target :truss4 ; hg:expressedIn :plantFrame ; hg:zMin 0.2 .\n"
                 ":truss4 a tom:Truss ; hg:rank 4 ; hg:partOf :plant ; "
                 "hg:physicallyConnectedTo :stem .\n"
                 ":truss4OnStem a hg:GeometricConnection ; hg:source :stem ; hg:target :truss4 ; "
                 "hg:expressedIn :plantFrame ; hg:zMin 0.84 ; hg:zMax 1.2 .",
                 "node :truss4AboveTruss3: a spacing between two trusses needs both hg:zMin and "
                 "hg:zMax (how far above, at least and at most)", id="a spacing without zMax"),
    pytest.param("<http://example.org/truss9> a tom:Truss ; hg:rank 4 ; hg:partOf :plant ; "
                 "hg:physicallyConnectedTo :stem .\n"
                 ":truss9OnStem a hg:GeometricConnection ; hg:source :stem ; "
                 "hg:target <http://example.org/truss9> ; hg:expressedIn :plantFrame ; "
                 "hg:zMin 0.9 ; hg:zMax 1.0 .",
                 "node <http://example.org/truss9>: a truss outside the plant's base IRI "
                 "<https://w3id.org/hypograph/plant/p/>; write its IRI relative to the file "
                 "(@prefix : <> .)", id="one truss with an absolute IRI"),
    pytest.param(":plant tom:trussesSetPerDayMax 1.5 .", "node :plant, property "
                 "tom:trussesSetPerDayMax: tom:trussesSetPerDayMax must be one decimal in [0, 1] "
                 "trusses a day (value 1.5)", id="more than a truss a day"),
])
def test_more_shapes_of_spacings_and_trusses(tmp_path: Path, change: str, first: str) -> None:
    path = tmp_path / "p.ttl"
    path.write_text((DATA / "byte_order_mark.ttl").read_text(encoding="utf-8-sig") + change + "\n")
    report = validate_file(path, base_iri=plant_base("p"), owl=False)
    assert report.violations[0] == first
