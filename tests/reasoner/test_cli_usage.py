"""What a user learns from the command line itself: the version, a help text and the default of
every option, the shipped example queries, and the stock clingo under a name of its own."""

from __future__ import annotations

import argparse
import importlib.metadata
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from reasoner.cli import build_parser, main
from reasoner.resources import example_queries, rules_dir

ROOT = Path(__file__).resolve().parents[2]


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    (verbs,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return {"": parser, **verbs.choices}


def _options(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions if not isinstance(
        a, argparse._HelpAction | argparse._VersionAction | argparse._SubParsersAction)]


@pytest.mark.parametrize(("verb", "parser"), _subcommands().items(), ids=lambda v: v or "top")
def test_every_option_of_every_verb_has_a_help_text_and_shows_its_default(
        verb: str, parser: argparse.ArgumentParser) -> None:
    text = " ".join(parser.format_help().split())
    for action in _options(parser):
        name = "/".join(action.option_strings) or action.dest
        assert action.help and action.help.strip(), f"hypograph {verb}: {name} has no help text"
        if action.default is not None and action.default is not False and action.option_strings:
            assert f"(default: {action.default})" in text, f"hypograph {verb}: {name} hides its " \
                f"default {action.default!r}"


def test_the_version_comes_from_the_package_metadata(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"hypograph {importlib.metadata.version('hypograph')}"


def test_no_console_script_is_called_clingo() -> None:
    # A script named clingo in the venv would shadow a native clingo on the user's PATH.
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert "clingo" not in scripts
    assert scripts["hypograph-clingo"] == "reasoner.clingo_command:main"


def test_hypograph_rules_forwards_every_argument_to_the_stock_clingo() -> None:
    rules = rules_dir()
    done = subprocess.run(
        [sys.executable, "-m", "reasoner.cli", "rules", str(rules / "association.lp"),
         str(rules / "examples" / "three_truss_two_detections.lp"), "--opt-mode=optN", "0",
         "--quiet=1"], capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode == 30, done.stderr   # clingo's OPTIMUM FOUND
    answers = [line for line in done.stdout.splitlines() if "assign(" in line]
    # --quiet=1 prints the optimal answers only: the two matchings with one outlier
    assert sorted(answers) == ["outlier(d3) assign(d1,truss1) assign(d2,truss2)",
                               "outlier(d3) assign(d1,truss2) assign(d2,truss3)"]


def test_query_runs_a_shipped_example_by_name(capsys: pytest.CaptureFixture[str]) -> None:
    assert set(example_queries()) >= {"select_trusses", "why_refuted", "alternatives"}
    assert main(["query", "--example", "select_trusses", "--plant", "three_truss"]) == 0
    assert capsys.readouterr().out.rstrip().endswith("(3 rows)")


@pytest.mark.parametrize("argv", [["query", "--example", "no_such_query"], ["query"],
                                  ["query", "x.rq", "--example", "select_trusses"]])
def test_a_wrong_example_or_no_query_names_the_examples(
        argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.startswith("hypograph: error: ") and err.count("\n") == 1
    assert "select_trusses, where_should_truss_be, why_refuted" in err


def test_the_wheel_ships_every_data_folder_the_code_looks_up() -> None:
    # reasoner/resources.py finds ontology/, rules/ and examples/ under reasoner/_data/ in a wheel.
    wheel = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["hatch"]["build"]
    shipped = wheel["targets"]["wheel"]["force-include"]
    for folder in ("ontology", "rules", "examples"):
        assert shipped.get(folder) == f"reasoner/_data/{folder}"
        assert (ROOT / folder).is_dir()
