"""The exceptions of hypograph.

Every error a user can cause is a :class:`HypographError`; its message names what is wrong and
where, so the CLI can print it as one line and exit non-zero. A skill that fails raises
:class:`SkillError`, which is the skills' own error (:mod:`skills` imports nothing of the
reasoner), and the CLI prints it the same way.
"""

from __future__ import annotations

from skills.errors import SkillError as SkillError  # re-exported: the one class


class HypographError(Exception):
    """Base class of every error a user can act on."""


class InputError(HypographError):
    """A file, scenario or argument that cannot be used as given."""


class ValidationError(InputError):
    """An RDF file that parses but breaks the SHACL shapes or the ontology.

    Attributes:
        violations: one human-readable line per violation (node, property, message).
    """

    def __init__(self, message: str, violations: list[str] | None = None) -> None:
        super().__init__(message)
        self.violations = list(violations or [])


class ScenarioError(InputError):
    """A scenario TOML file with an unknown key, prior, truss name or an impossible value."""


class QueryError(HypographError):
    """A SPARQL query that does not parse or cannot be evaluated."""


class StoreError(HypographError):
    """A store that cannot be opened, or an endpoint that does not answer."""


class MeasurementError(InputError):
    """A measurement with a non-finite value or a position outside its frame's plausible extent."""


class RuleError(HypographError):
    """A rule file that does not ground or solve, or facts that reference undefined atoms."""
