"""The world model: prior knowledge, measurements and hypotheses in named graphs.

One :class:`WorldModel` hides whether the store is in memory, on disk, or a remote SPARQL 1.1
endpoint; the same ``.rq`` queries (in ``reasoner/world_model/queries/``) run on all three.
Writes are append-only with fresh IRIs (Oxigraph does not detect write-write conflicts): a
detection, a hypothesis, a refutation or a conclusion is a new node, and states are derived by
queries. Reasoning never deletes: refuted and superseded hypotheses keep their graphs.

The class is put together from one part per kind of named graph:

* :mod:`~reasoner.world_model.session` — the store: select, ask, insert, graphs, dump;
* :mod:`~reasoner.world_model.prior` — the ontology, skills and plant-model (prior) graphs;
* :mod:`~reasoner.world_model.frames` — the localisation graphs and positions along frame chains;
* :mod:`~reasoner.world_model.measurements` — tasks and one graph per skill execution;
* :mod:`~reasoner.world_model.hypotheses` — hypothesis graphs and the hypothesis index graph;
* :mod:`~reasoner.world_model.neighbours` — in a row, evidence about the neighbouring plants;
* :mod:`~reasoner.world_model.instances` — the instance graphs: what each plant is known to
  have after the visits that concluded, revised, never overwritten;
* :mod:`~reasoner.world_model.decision` — what one decision reads, in one request to an endpoint;

and :mod:`~reasoner.world_model.terms` reads values out of query rows for all of them. Each
write-side module builds its quads in pure functions (``execution_quads``, ``family_quads``, …)
that can be checked without a store.

Example:
    >>> wm = WorldModel()
    >>> plant = wm.load_plant("three_truss")
    >>> [t.name for t in wm.trusses(plant)]
    ['truss1', 'truss2', 'truss3']
"""

from __future__ import annotations

from pathlib import Path

from reasoner.errors import InputError, StoreError
from reasoner.world_model.decision import Decisions
from reasoner.world_model.instances import Instances
from reasoner.world_model.neighbours import Neighbours
from reasoner.world_model.session import DEFAULT_QUERY_TIMEOUT, open_backend, query_text

__all__ = ["DEFAULT_QUERY_TIMEOUT", "WorldModel", "open_world_model", "query_text"]


class WorldModel(Decisions, Neighbours, Instances):
    """A named-graph world model over pyoxigraph or a SPARQL endpoint.

    Args:
        path: folder of an on-disk store (created if missing); None keeps it in memory.
        endpoint: URL of a SPARQL 1.1 endpoint instead of an embedded store.
        max_extent: measurements farther than this from the robot base (m) are rejected.
        load_ontology: load the ontology and skill descriptions unless they are there already.
        query_timeout: the time bound of every query in seconds (default
            ``DEFAULT_QUERY_TIMEOUT``, 10 s; None for none). A query past it raises a
            :class:`~reasoner.errors.QueryError` naming the query file and the bound.
    """

    def __init__(
        self,
        *,
        path: str | Path | None = None,
        endpoint: str | None = None,
        max_extent: float = 10.0,
        load_ontology: bool = True,
        query_timeout: float | None = DEFAULT_QUERY_TIMEOUT,
    ) -> None:
        if query_timeout is not None and not query_timeout > 0:
            raise InputError(f"query_timeout must be a positive number of seconds, not "
                             f"{query_timeout}")
        super().__init__(open_backend(path, endpoint))
        self.query_timeout = query_timeout
        self.max_extent = max_extent
        if load_ontology:
            self.ensure_ontology()


def open_world_model(
    store: str | Path | None = None, endpoint: str | None = None, *,
    query_timeout: float | None = DEFAULT_QUERY_TIMEOUT,
) -> WorldModel:
    """Open the world model a CLI user asked for (``--store PATH`` or ``--endpoint URL``)."""
    try:
        return WorldModel(path=store, endpoint=endpoint, query_timeout=query_timeout)
    except StoreError:
        raise
    except OSError as error:
        raise StoreError(f"cannot open store {store or endpoint}: {error}") from None
