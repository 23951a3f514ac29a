"""Shared fixtures: world models on every backend, including a real ``oxigraph serve``."""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest

from reasoner.world_model import WorldModel

DATA = Path(__file__).parent / "data"


def _oxigraph_binary() -> str | None:
    beside = Path(sys.executable).parent / "oxigraph"
    if beside.is_file():
        return str(beside)
    return shutil.which("oxigraph")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


@pytest.fixture(scope="session")
def oxigraph_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """An ``oxigraph serve`` on 127.0.0.1 for the whole session; yields its URL."""
    binary = _oxigraph_binary()
    if binary is None:
        pytest.fail("the oxigraph server binary is missing: pip install 'oxigraph>=0.5.8,<0.6'")
    port = _free_port()
    location = tmp_path_factory.mktemp("oxigraph")
    process = subprocess.Popen(
        [binary, "serve", "--location", str(location), "--bind", f"127.0.0.1:{port}"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 20
    while True:
        try:
            urllib.request.urlopen(f"{url}/query?query=ASK%7B%7D", timeout=1).read()
            break
        except OSError:
            if process.poll() is not None or time.monotonic() > deadline:
                err = process.stderr.read().decode() if process.stderr else ""
                process.kill()
                pytest.fail(f"oxigraph serve did not start: {err}")
            time.sleep(0.1)
    yield url
    process.terminate()
    process.wait(timeout=10)


@pytest.fixture(params=["memory", "disk", "remote"])
def wm(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[WorldModel]:
    """An empty world model (ontology loaded) on each backend in turn."""
    if request.param == "memory":
        model = WorldModel()
    elif request.param == "disk":
        model = WorldModel(path=tmp_path / "store")
    else:
        url = request.getfixturevalue("oxigraph_server")
        data = b"update=DROP%20ALL"
        urllib.request.urlopen(urllib.request.Request(f"{url}/update", data=data)).read()
        model = WorldModel(endpoint=url)
    yield model
    model.close()


@pytest.fixture
def memory_wm() -> WorldModel:
    """An in-memory world model with the three-truss plant loaded and posed."""
    model = WorldModel()
    model.load_plant("three_truss")
    model.set_plant_pose("three_truss", [0.95, 0.0])
    return model
