"""The SPARQL server a run starts: on a temporary on-disk store, or in the server's memory."""

from __future__ import annotations

from reasoner.world_model import WorldModel
from sim.server import OxigraphServer


def test_a_server_in_memory_keeps_the_world_model_and_writes_no_store_folder() -> None:
    with OxigraphServer(memory=True) as server:
        with WorldModel(endpoint=server.url) as wm:
            plant = wm.load_plant("three_truss")
            assert [t.name for t in wm.trusses(plant)] == ["truss1", "truss2", "truss3"]
        assert not server.location.exists()


def test_a_server_on_disk_keeps_its_store_in_the_folder() -> None:
    with OxigraphServer() as server:
        with WorldModel(endpoint=server.url) as wm:
            wm.load_plant("three_truss")
        assert server.location.is_dir()
