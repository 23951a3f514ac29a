"""pybullet, imported once and quietly: the modules of :mod:`sim` take ``p`` from here.

pybullet's C extension prints ``pybullet build time: …`` on the process's standard error when it
is imported, which would turn every one-line error of the command line into two lines. The import
runs with file descriptor 2 pointed at the null device, and only then.
"""

from __future__ import annotations

import os
import sys
from types import ModuleType


def _import_quietly() -> ModuleType:
    try:
        if sys.stderr is not None:
            sys.stderr.flush()
        saved: int | None = os.dup(2)
    except (OSError, ValueError):  # no standard error to silence
        saved = None
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        if saved is not None:
            os.dup2(null, 2)
        import pybullet  # noqa: F401
    finally:
        if saved is not None:
            os.dup2(saved, 2)
            os.close(saved)
        os.close(null)
    return sys.modules["pybullet"]


p = _import_quietly()
"""The pybullet module."""
