"""Write the plants of the rule tests (``tests/rules/data/<model>.lp``) from the shipped models.

A rule test should run on the plant the reasoner sees, not on numbers copied by hand that drift
from ``ontology/plants/*.ttl``. The facts here are the ones the association hands to the rules
(:meth:`reasoner.association.Associator.model_facts`: the same queries, the same conversion to
millimetres, the same default tolerances), with the plant's IRIs shortened to their local names
(``truss1``) so that a test case can name the trusses.

    python tools/plant_facts.py            # rewrite tests/rules/data/<model>.lp for every model
    python tools/plant_facts.py --check    # exit 1, naming the file, if one differs from its model

``tests/tools/test_plant_facts.py`` runs the check, so a fixture cannot drift again.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from reasoner.association import Associator
from reasoner.resources import plant_models
from reasoner.rule_engine import Fact, constant, fact, value
from reasoner.vocabulary import local_name
from reasoner.world_model import WorldModel

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = ROOT / "tests" / "rules" / "data"


def _short(symbol: Fact, base: str) -> Fact:
    """An IRI under the plant's base as a constant of its local name; anything else unchanged."""
    if str(symbol).startswith('"' + base):
        return constant(local_name(str(value(symbol))))
    return symbol


def fixture_text(model: str) -> str:
    """The fixture of a shipped plant model: a comment naming its source, then one fact a line."""
    source = plant_models()[model]
    with WorldModel() as wm:
        plant = wm.load_plant(model)
        facts = Associator(wm, plant).model_facts()
        base = wm.trusses(plant)[0].iri.value.rsplit("/", 1)[0] + "/"
    lines = [f"% The plant of {source.relative_to(ROOT).as_posix()} as the association sees it (mm),",
             "% written by tools/plant_facts.py: edit the model and run it, never this file."]
    for symbol in facts:
        short = fact(symbol.name, *(_short(a, base) for a in symbol.arguments))
        lines.append(f"{short}.")
    return "\n".join(lines) + "\n"


def _shown(path: Path) -> Path:
    return path.relative_to(ROOT) if path.is_relative_to(ROOT) else path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true",
                        help="only compare the fixtures with the models; exit 1 if one differs")
    args = parser.parse_args(argv)
    stale = []
    for model in plant_models():
        path = FIXTURES / f"{model}.lp"
        text = fixture_text(model)
        if path.is_file() and path.read_text(encoding="utf-8") == text:
            continue
        if args.check:
            stale.append(path)
        else:
            path.write_text(text, encoding="utf-8")
            print(f"wrote {_shown(path)}")
    for path in stale:
        print(f"{_shown(path)}: differs from its plant model "
              "(run python tools/plant_facts.py)", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
