"""The ground truth of a simulated episode, as quads for the world model's ground-truth graph.

Only the simulator knows where the trusses really are. It writes them into their own named graph
(``GROUND_TRUTH_GRAPH``) with the world model's generic insert, keyed by the task that ran the
episode (so two episodes on one plant never mix), together with which episode of which scenario
it was; a stored episode can then be reported and scored afterwards from the store alone. The
reasoning never reads that graph.

Example:
    >>> from pyoxigraph import NamedNode
    >>> task = NamedNode("https://w3id.org/hypograph/run/t1")
    >>> quads = ground_truth_quads(task, "p1", ("2.1", 0, 21),
    ...                            [("truss1", (0.87, 0.0, 0.36)), (None, (0.9, 0.2, 0.5))])
    >>> len(quads)  # the episode (3), seven per truss, and the model truss it realises
    18
    >>> [q.object.value for q in quads if q.predicate.value.endswith("#target")]
    ['https://w3id.org/hypograph/plant/p1/truss1']
"""

from __future__ import annotations

from collections.abc import Sequence

from pyoxigraph import Literal, NamedNode, Quad

from reasoner.vocabulary import GROUND_TRUTH_GRAPH, HG, RDF_TYPE, ROBOT_FRAME, plant_base
from skills.types import Vec3


def ground_truth_quads(
    task: NamedNode, plant: str, episode: tuple[str, int, int],
    trusses: Sequence[tuple[str | None, Vec3]], *, plants: Sequence[str | None] = (),
) -> list[Quad]:
    """The real truss centres of ``plant`` (robot frame) during ``task``, as connections from
    the robot frame, and the episode the task ran.

    Args:
        task: the task that ran the episode.
        plant: the plant's name in the world model.
        episode: ``(scenario name, episode index, seed)``.
        trusses: ``(model truss name or None for an extra truss, centre)`` of every truss, as
            :meth:`sim.episode.Episode.ground_truth` gives them.
        plants: in a row, per truss the neighbouring plant it hangs on (None: ``plant``); its
            name then names that plant's model truss.
    """
    g = GROUND_TRUTH_GRAPH
    scenario, index, seed = episode
    q = [Quad(task, HG.scenario, Literal(scenario), g), Quad(task, HG.episode, Literal(index), g),
         Quad(task, HG.seed, Literal(seed), g)]
    for i, (name, xyz) in enumerate(trusses):
        node = NamedNode(f"{task.value}/groundTruth/{i}")
        q += [Quad(node, RDF_TYPE, HG.GeometricConnection, g), Quad(node, HG.partOfTask, task, g),
              Quad(node, HG.source, ROBOT_FRAME, g), Quad(node, HG.expressedIn, ROBOT_FRAME, g),
              Quad(node, HG.x, Literal(float(xyz[0])), g),
              Quad(node, HG.y, Literal(float(xyz[1])), g),
              Quad(node, HG.z, Literal(float(xyz[2])), g)]
        owner = plants[i] if i < len(plants) else None
        if name is not None:
            q.append(Quad(node, HG.target, NamedNode(plant_base(owner or plant) + name), g))
    return q
