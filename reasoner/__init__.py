"""hypograph reasoner: the world model, its queries, the rule bridge and the query machine."""

from __future__ import annotations

__all__ = ["__version__"]
__version__ = "0.1.0"
