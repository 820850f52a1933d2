"""pytest fixtures: the real silhouette server on a free loopback port, and scans of
demo rooms written by silhouette-sim (the binaries of the build under test, named by
SILHOUETTE_BIN_DIR: ctest sets it; else ../../../build/bin)."""

from __future__ import annotations

import os
import socket
import subprocess
import time
from pathlib import Path

import pytest

from silhouette_client import Client

BIN_DIR = Path(os.environ.get("SILHOUETTE_BIN_DIR",
                              Path(__file__).resolve().parents[3] / "build" / "bin"))


def _binary(name: str) -> Path:
    path = BIN_DIR / name
    if not path.is_file():
        pytest.fail(f"{path}: not built (set SILHOUETTE_BIN_DIR)")
    return path


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """silhouette-server on a fresh store; stopped (SIGTERM) at the end."""

    def __init__(self, store: Path, *args: str):
        self.address = f"127.0.0.1:{_free_port()}"
        self.log = store.with_suffix(".log")
        with open(self.log, "w") as log:
            self.process = subprocess.Popen(
                [str(_binary("silhouette-server")), "--listen", self.address, "--store",
                 str(store), *args], stdout=log, stderr=subprocess.STDOUT)
        client = Client(self.address, timeout=5)
        deadline = time.monotonic() + 120
        try:
            while True:
                if self.process.poll() is not None:
                    raise RuntimeError(f"server exited: {self.log.read_text()[-2000:]}")
                try:
                    if client.health() == "SERVING":
                        return
                except Exception:  # not listening yet
                    pass
                if time.monotonic() > deadline:
                    raise RuntimeError(f"server not SERVING in 120 s: {self.log.read_text()[-2000:]}")
                time.sleep(0.05)
        finally:
            client.close()

    def stop(self) -> None:
        self.process.terminate()
        try:
            self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()


@pytest.fixture(scope="session")
def server(tmp_path_factory):
    """A server with the shipped person class (its seed), shared by the session."""
    s = Server(tmp_path_factory.mktemp("server") / "store.db")
    yield s
    s.stop()


@pytest.fixture()
def client(server):
    with Client(server.address) as c:
        yield c


@pytest.fixture(scope="session")
def demo_scans(tmp_path_factory):
    """Four demo rooms as PCD files, each with a person whose point indices lie beside
    it (OUT.indices), as silhouette-sim writes them."""
    out = tmp_path_factory.mktemp("scans")
    scans = []
    for index in range(4):
        path = out / f"room{index}.pcd"
        subprocess.run([str(_binary("silhouette-sim")), "demo", "--index", str(index),
                        "--seed", "11", "--out", str(path), "--indices"], check=True,
                       stdout=subprocess.DEVNULL)
        indices = [int(t) for t in Path(str(path) + ".indices").read_text().split()]
        assert indices, f"{path}: no person points"
        scans.append((path, indices))
    return scans
