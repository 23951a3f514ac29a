"""Shared fixtures: world models on every backend, including a real ``oxigraph serve`` (one per
session) and, where it is installed, a Virtuoso Open Source server (a second SPARQL 1.1 server)."""

from __future__ import annotations

import shutil
import subprocess
import time
import urllib.parse
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest

from reasoner.errors import StoreError
from reasoner.world_model import WorldModel
from sim.server import OxigraphServer, free_port

DATA = Path(__file__).parent / "data"


def _wait_for(url: str, process: subprocess.Popen[bytes], seconds: float, what: str,
              log: Path | None = None) -> None:
    """Wait until ``url`` answers an ASK, or fail naming ``what`` (and its log's tail)."""
    deadline = time.monotonic() + seconds
    ask = urllib.parse.urlencode({"query": "ASK {}"})
    while True:
        try:
            urllib.request.urlopen(f"{url}?{ask}", timeout=1).read()
            return
        except OSError:
            if process.poll() is not None or time.monotonic() > deadline:
                process.kill()
                tail = log.read_text(errors="replace")[-2000:] if log and log.is_file() else ""
                pytest.fail(f"{what} did not start: {tail}")
            time.sleep(0.1)


def clear_endpoint(update_url: str) -> None:
    """Remove every graph of a test endpoint (``DROP ALL``)."""
    data = urllib.parse.urlencode({"update": "DROP ALL"}).encode()
    urllib.request.urlopen(urllib.request.Request(update_url, data=data), timeout=30).read()


@pytest.fixture(scope="session")
def oxigraph_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """An ``oxigraph serve`` on 127.0.0.1 for the whole session; yields its URL."""
    server = OxigraphServer(tmp_path_factory.mktemp("oxigraph"))
    try:
        server.start()
    except StoreError as error:
        pytest.fail(str(error))
    yield server.url
    server.stop()


@pytest.fixture
def endpoint(oxigraph_server: str) -> str:
    """The session's ``oxigraph serve``, emptied for this test."""
    clear_endpoint(f"{oxigraph_server}/update")
    return oxigraph_server


_VIRTUOSO_INI = """\
[Database]
DatabaseFile = {folder}/virtuoso.db
ErrorLogFile = {folder}/virtuoso.log
LockFile = {folder}/virtuoso.lck
TransactionFile = {folder}/virtuoso.trx
xa_persistent_file = {folder}/virtuoso.pxa
Striping = 0
TempStorage = TempDatabase

[TempDatabase]
DatabaseFile = {folder}/virtuoso-temp.db
TransactionFile = {folder}/virtuoso-temp.trx

[Parameters]
ServerPort = 127.0.0.1:{sql_port}
DisableUnixSocket = 1
ServerThreads = 10
CheckpointInterval = 0
NumberOfBuffers = 10000
MaxDirtyBuffers = 6000
DirsAllowed = .
CaseMode = 2

[HTTPServer]
ServerPort = 127.0.0.1:{http_port}
ServerRoot = {folder}
ServerThreads = 10
EnabledDavVSP = 0

[SPARQL]
ResultSetMaxRows = 1000000
MaxQueryExecutionTime = 60
"""


@pytest.fixture(scope="session")
def virtuoso_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """A Virtuoso Open Source server on free ports with a fresh database folder; yields its
    SPARQL endpoint (``…/sparql``, queries and updates alike). Skipped if Virtuoso is not
    installed."""
    binary = shutil.which("virtuoso-t")
    isql = shutil.which("isql-vt")
    if binary is None or isql is None:
        pytest.skip("Virtuoso Open Source is not installed (Debian: apt-get install "
                    "virtuoso-opensource-7-bin, as .ci/run does)")
    folder = tmp_path_factory.mktemp("virtuoso")
    sql_port, http_port = free_port(), free_port()
    ini = folder / "virtuoso.ini"
    ini.write_text(_VIRTUOSO_INI.format(folder=folder, sql_port=sql_port, http_port=http_port))
    process = subprocess.Popen([binary, "+foreground", "+configfile", str(ini)], cwd=folder,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{http_port}/sparql"
    try:
        _wait_for(url, process, 90, "Virtuoso", folder / "virtuoso.log")
        # a new database lets the anonymous SPARQL user read only; the tests write too
        subprocess.run([isql, f"127.0.0.1:{sql_port}", "dba", "dba",
                        'exec=grant SPARQL_UPDATE to "SPARQL";'],
                       check=True, capture_output=True, timeout=60)
        yield url
    finally:
        process.terminate()
        process.wait(timeout=30)


@pytest.fixture(params=["memory", "disk", "remote"])
def wm(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[WorldModel]:
    """An empty world model (ontology loaded) on each backend in turn."""
    if request.param == "memory":
        model = WorldModel()
    elif request.param == "disk":
        model = WorldModel(path=tmp_path / "store")
    else:
        model = WorldModel(endpoint=request.getfixturevalue("endpoint"))
    yield model
    model.close()


@pytest.fixture(params=["memory", "remote"])
def any_wm(request: pytest.FixtureRequest) -> Iterator[WorldModel]:
    """An empty world model on the embedded store and on the endpoint (for the slower tests
    that run whole tasks; the on-disk store runs the same code as the one in memory)."""
    remote = request.param == "remote"
    model = WorldModel(endpoint=request.getfixturevalue("endpoint")) if remote else WorldModel()
    yield model
    model.close()


@pytest.fixture
def memory_wm() -> WorldModel:
    """An in-memory world model with the three-truss plant loaded and posed."""
    model = WorldModel()
    model.load_plant("three_truss")
    model.set_plant_pose("three_truss", [0.95, 0.0])
    return model
