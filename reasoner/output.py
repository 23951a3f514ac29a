"""Files a command writes (a picture, a page): checked before the work starts, written whole.

A bad path fails at once with one line naming it, before an episode runs or a store is read, and
a file is written to a temporary name beside it and then renamed, so that a failure never leaves
half a file behind.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from reasoner.errors import InputError


def check_writable(path: Path) -> Path:
    """``path``, if a file can be written there; else raise InputError naming what is wrong."""
    folder = path.parent
    if not folder.is_dir():
        raise InputError(f"cannot write {path}: no folder {folder} (create it first)")
    if path.is_dir():
        raise InputError(f"cannot write {path}: it is a folder (give a file name)")
    if not os.access(folder, os.W_OK):
        raise InputError(f"cannot write {path}: the folder {folder} is not writable")
    return path


def write_whole(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder, then rename it."""
    try:
        handle, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    except OSError as error:
        raise InputError(f"cannot write {path}: {error.strerror or error}") from None
    try:
        with os.fdopen(handle, "wb") as f:
            f.write(data)
        os.chmod(name, 0o644)
        os.replace(name, path)
    except OSError as error:
        Path(name).unlink(missing_ok=True)
        raise InputError(f"cannot write {path}: {error.strerror or error}") from None
