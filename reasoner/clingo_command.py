"""The ``clingo`` command of the virtual environment.

The clingo wheel on PyPI ships the solver as a library and ``python -m clingo``, but no ``clingo``
executable. This entry point runs the same stock application, so every rule file can be run
from a shell as ``clingo rules/association.lp FACTS.lp --opt-mode=optN 0``.
"""

from __future__ import annotations

import sys

from clingo.__main__ import PyClingoApplication
from clingo.application import clingo_main


def main() -> int:
    """Run clingo on the command-line arguments; returns clingo's exit code."""
    code: int = clingo_main(PyClingoApplication(), sys.argv[1:])  # type: ignore[no-untyped-call]
    return code


if __name__ == "__main__":
    sys.exit(main())
