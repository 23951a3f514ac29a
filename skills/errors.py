"""The exception of the skills.

The skills stand on their own (they import nothing of :mod:`reasoner`), so their error is
defined here; :class:`reasoner.errors.SkillError` is this same class, and the ``hypograph``
command line prints it as one line like the reasoner's own errors.
"""

from __future__ import annotations


class SkillError(Exception):
    """A skill that cannot be configured as asked, or a rig that failed while it executed.

    An unreachable viewpoint is not an error: it is reported as an event.
    """
