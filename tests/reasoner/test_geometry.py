"""Composing geometric connections across frames (REP 103: metres, radians, z up)."""

from __future__ import annotations

import math

import numpy as np
import pyoxigraph as ox
import pytest

from reasoner.errors import InputError
from reasoner.geometry import Connection, FrameGraph, yaw_quaternion
from reasoner.vocabulary import HG, RDF_TYPE, ROBOT_FRAME
from reasoner.world_model import WorldModel


def test_truss_relative_to_truss_relative_to_stem_in_plant_in_robot_frame() -> None:
    # plant frame 1 m ahead of the robot, turned 90° left; stem 5 cm off the plant origin;
    # truss1 0.3–0.4 m up the stem; truss2 0.2–0.3 m above truss1 (relative connection only)
    graph = FrameGraph([
        Connection("c0", "robot", "plant", "robot", (1.0, 0.0, 0.0), (1.0, 0.0, 0.0),
                   rotation=yaw_quaternion(math.pi / 2)),
        Connection("c1", "plant", "stem", "plant", (0.05, 0.0, 0.0), (0.05, 0.0, 0.0)),
        Connection("c2", "stem", "truss1", "plant", (0.0, 0.0, 0.3), (0.0, 0.0, 0.4)),
        Connection("c3", "truss1", "truss2", "plant", (0.0, 0.0, 0.2), (0.0, 0.0, 0.3)),
    ])
    position = graph.position("truss2", "robot")
    assert np.allclose(position.mean, [1.0, 0.05, 0.6])       # plant x points along robot y
    assert np.allclose(position.low, [1.0, 0.05, 0.5])
    assert np.allclose(position.high, [1.0, 0.05, 0.7])
    assert np.allclose(graph.inverse_transform([1.0, 0.05, 0.6], "plant", "robot"), [0.05, 0.0, 0.6])


def test_a_chain_that_does_not_reach_the_frame_is_an_error() -> None:
    graph = FrameGraph([Connection("c", "stem", "truss", "plant", (0, 0, 0.3), (0, 0, 0.3))])
    with pytest.raises(InputError, match="no chain of geometric connections"):
        graph.position("truss", "robot")


def test_the_chain_query_composes_connections_stored_in_the_world_model() -> None:
    wm = WorldModel()
    plant = wm.load_plant("three_truss")
    wm.set_plant_pose(plant, [0.9, -0.2], yaw=0.0)
    truss3 = wm.trusses(plant)[2]
    # a truss above truss3 known only relative to it (0.2-0.3 m above), added to the prior
    extra = ox.NamedNode(truss3.iri.value.replace("truss3", "truss4"))
    conn = ox.NamedNode(extra.value + "AboveTruss3")
    frame = ox.NamedNode(truss3.iri.value.replace("truss3", "plantFrame"))
    g = wm.prior_graph(plant)
    wm.insert([ox.Quad(conn, RDF_TYPE, HG.GeometricConnection, g),
               ox.Quad(conn, HG.source, truss3.iri, g), ox.Quad(conn, HG.target, extra, g),
               ox.Quad(conn, HG.expressedIn, frame, g),
               ox.Quad(conn, HG.zMin, ox.Literal(0.2), g), ox.Quad(conn, HG.zMax, ox.Literal(0.3), g)])
    rows = wm.select("select_connection_chain", {"object": extra},
                     default_graph=[g, *[x for x in wm.graphs() if "localisation" in x.value]])
    assert {r["connection"].value for r in rows} >= {conn.value, truss3.iri.value + "OnStem"}
    # robot <- plant pose <- stem <- truss3 (0.66-0.98 m up the stem) <- truss4 (+0.2-0.3 m)
    position = wm.position(plant, extra, ROBOT_FRAME)
    assert np.allclose(position.mean, [0.9, -0.2, 1.07])
    assert np.allclose(position.low[2], 0.86) and np.allclose(position.high[2], 1.28)
    assert np.allclose(wm.position(plant, truss3.iri, ROBOT_FRAME).mean, [0.9, -0.2, 0.82])
