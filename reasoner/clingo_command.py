"""The stock clingo application, under names that cannot shadow a native clingo.

The clingo wheel on PyPI ships the solver as a library and ``python -m clingo``, but no ``clingo``
executable. hypograph runs the same stock application (through the rules bridge, the one module
that talks to clingo) as ``hypograph rules …`` and as the ``hypograph-clingo`` script, so every
rule file can be run from a shell, e.g.
``hypograph rules rules/association.lp FACTS.lp --opt-mode=optN 0 --quiet=1``. Neither is called
``clingo``: a native clingo on the user's PATH stays the one that ``clingo`` runs.
"""

from __future__ import annotations

import sys

from reasoner.rule_engine import clingo_application


def main() -> int:
    """Entry point of the ``hypograph-clingo`` console script; returns clingo's exit code."""
    return clingo_application(sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
