"""The ``clingo`` command of the virtual environment.

The clingo wheel on PyPI ships the solver as a library and ``python -m clingo``, but no ``clingo``
executable. This entry point runs the same stock application (through the rules bridge, the one
module that talks to clingo), so every rule file can be run from a shell as
``clingo rules/association.lp FACTS.lp --opt-mode=optN 0``.
"""

from __future__ import annotations

import sys

from reasoner.rule_engine import clingo_application


def main() -> int:
    """Run clingo on the command-line arguments; returns clingo's exit code."""
    return clingo_application(sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
