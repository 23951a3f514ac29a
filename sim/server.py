"""A SPARQL 1.1 server for a run: ``oxigraph serve`` on a free loopback port.

``hypograph row`` without ``--endpoint`` starts one for the run, with its store in a temporary
folder, and stops it after; the tests start one per session. The binary comes with the
``oxigraph`` package from PyPI, beside the Python executable (else it is looked up on PATH).

Example:
    >>> with OxigraphServer() as server:  # doctest: +SKIP
    ...     WorldModel(endpoint=server.url)
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from pathlib import Path
from types import TracebackType
from typing import Self

from reasoner.errors import StoreError


def oxigraph_binary() -> str | None:
    """The ``oxigraph`` server binary: beside ``sys.executable`` (the PyPI package puts it
    there), else on PATH; None if there is none."""
    beside = Path(sys.executable).parent / "oxigraph"
    if beside.is_file():
        return str(beside)
    return shutil.which("oxigraph")


def free_port() -> int:
    """A TCP port on 127.0.0.1 that is free now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def answers(url: str, timeout: float = 1.0) -> bool:
    """Whether the SPARQL endpoint at ``url`` answers a query (``ASK {}`` on ``URL/query``)."""
    ask = urllib.parse.urlencode({"query": "ASK {}"})
    try:
        with urllib.request.urlopen(f"{url.rstrip('/')}/query?{ask}", timeout=timeout) as reply:
            reply.read()
        return True
    except (OSError, ValueError):
        return False


class OxigraphServer:
    """``oxigraph serve`` on 127.0.0.1 (or ``host``), for as long as the ``with`` block runs.

    Args:
        location: the store folder; None for a temporary one, removed when the server stops.
        start_timeout: seconds to wait for the server to answer.
        memory: keep the store in the server's memory instead (``location`` is then not used;
            everything is gone when the server stops).
        host: the address to listen on (another than loopback: robots on other machines
            reach the server, and so does anyone on that network: it has no access control).

    Attributes:
        url: the endpoint, ``http://HOST:PORT`` (set once started).
        log: the file the server's messages go to.
    """

    def __init__(self, location: str | Path | None = None, *, start_timeout: float = 20.0,
                 memory: bool = False, host: str = "127.0.0.1") -> None:
        self.memory = memory
        self.host = host
        self._temporary = tempfile.TemporaryDirectory(prefix="hypograph-oxigraph-") \
            if location is None else None
        folder = Path(self._temporary.name) if self._temporary else Path(location or ".")
        self.location = folder / "store" if self._temporary else folder
        self.log = (folder if self._temporary else folder.parent) / "oxigraph.log"
        self.start_timeout = start_timeout
        self.url = ""
        self._process: subprocess.Popen[bytes] | None = None

    def start(self) -> str:
        """Start the server and wait until it answers; return its URL.

        Raises:
            StoreError: the binary is missing, or the server did not start (its log's tail).
        """
        binary = oxigraph_binary()
        if binary is None:
            raise StoreError("the oxigraph server binary is missing: pip install "
                             "'oxigraph>=0.5.8,<0.6' (or give --endpoint URL)")
        port = free_port()
        with self.log.open("wb") as out:
            self._process = subprocess.Popen(
                [binary, "serve",
                 *([] if self.memory else ["--location", str(self.location)]),
                 "--bind", f"{self.host}:{port}"],
                stdout=subprocess.DEVNULL, stderr=out)
        self.url = f"http://{self.host}:{port}"
        deadline = time.monotonic() + self.start_timeout
        while not answers(self.url):
            if self._process.poll() is not None or time.monotonic() > deadline:
                self._process.kill()
                self._process.wait()
                tail = self.log.read_text(errors="replace").strip().splitlines()[-1:] \
                    if self.log.is_file() else []
                self.stop()
                raise StoreError(f"oxigraph serve did not start on {self.url}"
                                 + (f": {tail[0]}" if tail else ""))
            time.sleep(0.05)
        return self.url

    def stop(self) -> None:
        """Stop the server (and remove a temporary store)."""
        if self._process is not None:
            if self._process.poll() is None:
                self._process.terminate()
                try:
                    self._process.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    self._process.kill()
                    self._process.wait()
            self._process = None
        if self._temporary is not None:
            self._temporary.cleanup()
            self._temporary = None

    def __enter__(self) -> Self:
        self.start()
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 trace: TracebackType | None) -> None:
        self.stop()
