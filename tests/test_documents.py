"""The user's documents (README.md, docs/*.md) stand alone: they cite nothing a user does not
have, and every file they link to is in the repository."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_a_document_cites_no_design_notes_a_user_does_not_have(document: Path) -> None:
    for number, line in enumerate(document.read_text().splitlines(), 1):
        for word in ("DESIGN", "../shared", "§"):
            assert word not in line, f"{document.name}:{number}: {word!r} cites the design notes"


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_of_a_document_names_a_file_of_the_repository(document: Path) -> None:
    for target in re.findall(r"\]\(([^)\s]+)\)", document.read_text()):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue
        path = (document.parent / target.split("#")[0]).resolve()
        assert path.exists(), f"{document.name}: the link ({target}) names no file"
