"""The ``--json`` report a user gets is the one docs/report.schema.json describes."""

from __future__ import annotations

import contextlib
import copy
import io
import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from reasoner.cli import main

ROOT = Path(__file__).resolve().parents[2]
SCHEMA: dict[str, Any] = json.loads((ROOT / "docs" / "report.schema.json").read_text())


@pytest.fixture(scope="module")
def reports(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, Any]]:
    """A real ``run --scenario 2.1 --json`` (the shorthand: a situation name, not a file) and the
    ``report --json`` rebuilt from its store."""
    store = str(tmp_path_factory.mktemp("wm") / "wm")
    outputs = {}
    for name, argv in (("run", ["run", "--scenario", "2.1", "--json", "--width", "160",
                                "--store", store]),
                       ("report", ["report", "--store", store, "--json"])):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            assert main(argv) == 0
        outputs[name] = json.loads(out.getvalue())
    return outputs


@pytest.mark.parametrize("command", ["run", "report"])
def test_the_json_report_validates_against_the_schema_file(
        reports: dict[str, dict[str, Any]], command: str) -> None:
    report = reports[command]
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    jsonschema.validate(report, SCHEMA)
    assert report["scenario"] == "2.1" and report["status"] == "done"


def _keys(value: Any) -> set[str]:
    """Every key of a report, nested ones too, except the IRIs that key a map."""
    if isinstance(value, list):
        return set().union(*map(_keys, value))
    if not isinstance(value, dict):
        return set()
    return set().union(value, *(_keys(v) for k, v in value.items()
                                 if k not in ("associations", "trusses")))


def test_every_key_of_a_report_is_described_in_docs_report_md(
        reports: dict[str, dict[str, Any]]) -> None:
    doc = (ROOT / "docs" / "report.md").read_text()
    for key in _keys(reports["run"]):
        assert f"`{key}`" in doc, f"docs/report.md does not describe {key!r}"
    assert set(reports["run"]) <= set(SCHEMA["properties"])


@pytest.mark.parametrize(("path", "value"), [
    (("conclusion",), None),                   # done, but no conclusion
    (("status",), "finished"),                 # not a status
    (("detections", 0, "position"), [0.8, 0.0]),
    (("hypotheses", 0, "state"), "maybe"),
    (("evaluation", "outcome"), True),
])
def test_the_schema_refuses_a_broken_report(
        reports: dict[str, dict[str, Any]], path: tuple[Any, ...], value: Any) -> None:
    broken = copy.deepcopy(reports["run"])
    node = broken
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(broken, SCHEMA)
