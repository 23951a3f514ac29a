"""The plant's pose: append-only, one new pose per localisation, the current one by a query.

Every pose is a new observation with its time; the latest is current, and poses of the same
millisecond are told apart by IRI, so that every reader agrees. On a shared server, robots that
pose one plant at once leave one pose each, never one connection with several sets of values.
"""

from __future__ import annotations

import math
import multiprocessing
import uuid
from collections.abc import Sequence
from typing import Any

import pyoxigraph as ox
import pytest

from reasoner.vocabulary import HG, XSD_DATETIME, localisation_graph, plant_base
from reasoner.world_model import WorldModel
from reasoner.world_model.frames import pose_quads

POSES_QUERY = """PREFIX hg: <https://w3id.org/hypograph/core#>
PREFIX sosa: <http://www.w3.org/ns/sosa/>
SELECT ?g ?pose ?connection ?p ?value WHERE { GRAPH ?g {
  ?pose sosa:hasResult ?connection . ?connection ?p ?value } }"""


def _poses(wm: WorldModel, plant: str) -> dict[str, dict[str, list[float]]]:
    """Every pose in the localisation graph: its coordinates x, y, qz, each with all its values."""
    _, rows = wm.run_query(POSES_QUERY, {"g": localisation_graph(plant)})
    out: dict[str, dict[str, list[float]]] = {}
    for r in rows:
        name = r["p"].value.rsplit("#", 1)[-1]  # type: ignore[union-attr]
        if name in ("x", "y", "qz"):
            values = out.setdefault(r["pose"].value, {})  # type: ignore[union-attr]
            values.setdefault(name, []).append(float(r["value"].value))  # type: ignore[union-attr]
    return out


def _origin(wm: WorldModel, plant: str) -> tuple[float, float]:
    x, y, _ = wm.to_robot_frame(plant, [0.0, 0.0, 0.0])
    return round(x, 6), round(y, 6)


def test_a_new_pose_is_current_and_the_earlier_one_stays(wm: WorldModel) -> None:
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.95, 0.0])
    assert _origin(wm, plant) == (0.95, 0.0)
    wm.set_plant_pose(plant, [1.1, 0.2], yaw=0.5)  # within the same millisecond, as likely as not
    assert _origin(wm, plant) == (1.1, 0.2)
    assert sorted(v["x"] for v in _poses(wm, plant).values()) == [[0.95], [1.1]]


def test_each_robot_reads_the_poses_it_recorded_in_its_own_base_frame(wm: WorldModel) -> None:
    """Two robots at neighbouring plants each record both plants' poses, in their own base
    frames, on one world model: each must go on reading its own (the other's, newer, would move
    the plant by the distance between the robots); poses naming no robot stay readable."""
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.9, 0.0])  # before the robots: a pose naming no robot
    one, two = (ox.NamedNode(f"urn:example:robot/{n}") for n in (1, 2))
    wm.robot = one
    assert _origin(wm, plant) == (0.9, 0.0)
    wm.set_plant_pose(plant, [0.95, 0.1])
    wm.robot = two
    wm.set_plant_pose(plant, [0.95, -0.3])  # robot 2, a plant further on, sees it behind
    assert _origin(wm, plant) == (0.95, -0.3)
    wm.robot = one
    assert _origin(wm, plant) == (0.95, 0.1)
    wm.robot = None  # a reader that is no robot: the latest pose, whoever recorded it
    assert _origin(wm, plant) == (0.95, -0.3)


def _frame(plant: str) -> ox.NamedNode:
    return ox.NamedNode(plant_base(plant) + "plantFrame")  # :plantFrame of three_truss.ttl


def _at(stamp: str) -> ox.Literal:
    return ox.Literal(stamp, datatype=XSD_DATETIME)


@pytest.mark.parametrize("order", [(0, 1), (1, 0)], ids=["in-order", "reversed"])
def test_of_two_poses_of_one_millisecond_the_greater_iri_is_current(order: tuple[int, int]) -> None:
    wm = WorldModel()
    plant = wm.load_plant("three_truss")
    frame = _frame(plant)
    stamp = _at("2026-01-01T12:00:00.000+00:00")
    poses = [pose_quads(plant, frame, [x, 0.0, 0.0], 0.0, at=stamp,
                        pose=ox.NamedNode(f"{plant_base(plant)}pose/{name}"))
             for x, name in ((1.0, "a"), (2.0, "b"))]
    for i in order:
        wm.insert(poses[i])
    assert _origin(wm, plant) == (2.0, 0.0)


def test_a_later_pose_is_current_whatever_its_iri() -> None:
    wm = WorldModel()
    plant = wm.load_plant("three_truss")
    frame = _frame(plant)
    later, earlier = _at("2026-01-01T12:00:00.001+00:00"), _at("2026-01-01T12:00:00.000+00:00")
    wm.insert(pose_quads(plant, frame, [1.0, 0.0, 0.0], 0.0, at=later,
                         pose=ox.NamedNode(f"{plant_base(plant)}pose/a")))
    wm.insert(pose_quads(plant, frame, [2.0, 0.0, 0.0], 0.0, at=earlier,
                         pose=ox.NamedNode(f"{plant_base(plant)}pose/b")))
    assert _origin(wm, plant) == (1.0, 0.0)


def test_a_plant_without_a_pose_has_none() -> None:
    wm = WorldModel()
    plant = wm.load_plant("three_truss")
    assert wm.plant_pose(plant) is None


# --- on a shared server ----------------------------------------------------------------------


def _pose_at_once(barrier: Any, url: str, plant: str, position: Sequence[float], yaw: float,
                  done: Any) -> None:
    """Pose ``plant`` on the server, writing only once every poser is about to write (the
    worst interleaving: whatever a poser removes first, the others' writes come after it)."""
    wm = WorldModel(endpoint=url)
    write = wm._write

    def _write(quads: Sequence[ox.Quad]) -> None:
        barrier.wait(timeout=120)
        write(quads)

    wm._write = _write  # type: ignore[method-assign]
    wm.set_plant_pose(plant, position, yaw)
    done.put(tuple(position))


def test_four_robots_posing_one_plant_at_once_leave_four_whole_poses(oxigraph_server: str) -> None:
    wm = WorldModel(endpoint=oxigraph_server)
    plant = wm.load_plant("three_truss", f"posed-{uuid.uuid4().hex[:8]}")
    positions = [(0.9 + 0.05 * i, 0.1 * i) for i in range(4)]
    context = multiprocessing.get_context("spawn")
    barrier, done = context.Barrier(len(positions)), context.Queue()
    workers = [context.Process(target=_pose_at_once,
                               args=(barrier, oxigraph_server, plant, p, 0.1 * i, done))
               for i, p in enumerate(positions)]
    for worker in workers:
        worker.start()
    assert sorted(done.get(timeout=180) for _ in workers) == positions
    for worker in workers:
        worker.join(timeout=60)
        assert worker.exitcode == 0
    poses = _poses(wm, plant)
    assert len(poses) == 4
    # each pose is one writer's, whole: one value per coordinate, never a merge
    assert sorted((v["x"], v["y"]) for v in poses.values()) == [([x], [y]) for x, y in positions]
    for i, (x, _) in enumerate(positions):
        (pose,) = [v for v in poses.values() if v["x"] == [x]]
        assert pose["qz"] == [pytest.approx(math.sin(0.05 * i))]
    # every reader agrees on the current pose, and it is one of the four
    origins = {_origin(WorldModel(endpoint=oxigraph_server), plant) for _ in range(3)}
    assert len(origins) == 1 and origins <= {(round(x, 6), round(y, 6)) for x, y in positions}
    _, rows = wm.run_query("SELECT ?g ?p ?c ?x WHERE { GRAPH ?g { ?c ?p ?x } }",
                           {"g": localisation_graph(plant), "p": HG.x})
    assert len(rows) == 4
