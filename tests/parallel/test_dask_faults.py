"""A Dask scheduler that cannot be used, or dies mid-job: one line, a bounded wait, no output.

The scheduler and its worker are real processes (``dask scheduler``, ``dask
worker --no-nanny``, so a killed worker stays dead), on loopback ports.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from robokin.errors import ParallelError
from robokin.parallel.dask_executor import check_address

distributed = pytest.importorskip("distributed")
DASK = shutil.which("dask") or str(Path(sys.executable).with_name("dask"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _robokin(tmp_path, *argv, timeout=120):
    """(exit code, stdout, stderr, seconds) of ``python -m robokin.cli ARGV`` in tmp_path."""
    start = time.monotonic()
    done = subprocess.run(
        [sys.executable, "-m", "robokin.cli", *map(str, argv)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    return done.returncode, done.stdout, done.stderr, time.monotonic() - start


def _one_line(code, err):
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("robokin: error: "), err


@pytest.mark.parametrize(
    "address",
    [
        "notanaddress",
        "ucx://127.0.0.1:8786",
        "tls://127.0.0.1:8786",
        "inproc://x",
        "http://127.0.0.1:8786",
        "tcp://127.0.0.1:0",
        "tcp://127.0.0.1:70000",
        "tcp://bad_host!:8786",
        "tcp://127.0.0.1:8786\nsecond line",
        "tcp://" + "a" * 400 + ":1",
    ],
)
def test_addresses_robokin_cannot_use_are_refused_before_any_connection(address):
    start = time.monotonic()
    with pytest.raises(ParallelError) as err:
        check_address(address)
    assert time.monotonic() - start < 1.0  # the text is checked, no connection is tried
    assert err.value.where == "--dask"
    assert "\n" not in err.value.what and len(err.value.what) < 300


def test_usable_addresses_are_read():
    assert check_address("tcp://127.0.0.1:8786") == ("127.0.0.1", 8786)
    assert check_address("localhost:8786") == ("localhost", 8786)
    assert check_address("tcp://[::1]:8786") == ("::1", 8786)


@pytest.mark.slow
def test_a_bad_address_is_one_line_at_once(tmp_path):
    code, out, err, seconds = _robokin(tmp_path, "workspace", "planar_2r", "--dask", "ucx://x:1")
    _one_line(code, err)
    assert "ucx://" in err and list(tmp_path.iterdir()) == []


@pytest.fixture
def silent_server():
    """A TCP server that accepts connections and never says a word."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(16)
    held = []
    stop = threading.Event()

    def accept():
        server.settimeout(0.2)
        while not stop.is_set():
            try:
                held.append(server.accept()[0])
            except OSError:
                pass

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    try:
        yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    finally:
        stop.set()
        thread.join()
        for conn in held:
            conn.close()
        server.close()


@pytest.mark.slow
def test_a_server_that_never_answers_fails_within_the_timeout(silent_server, tmp_path):
    code, out, err, seconds = _robokin(
        tmp_path, "workspace", "planar_2r", "--dask", silent_server, "--dask-timeout", "2",
        "--plot", "ws.png",
    )  # fmt: skip
    _one_line(code, err)
    assert "no answer" in err
    assert seconds < 2 + 40  # the timeout, plus the start-up of a loaded machine (25 s seen)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_nothing_listening_fails_within_the_timeout(tmp_path):
    port = _free_port()
    code, out, err, seconds = _robokin(
        tmp_path, "workspace", "planar_2r", "--dask", f"tcp://127.0.0.1:{port}",
        "--dask-timeout", "2",
    )  # fmt: skip
    _one_line(code, err)
    assert "cannot connect" in err


class Cluster:
    """A scheduler process and, on demand, worker processes."""

    def __init__(self, tmp_path: Path):
        self.port = _free_port()
        self.address = f"tcp://127.0.0.1:{self.port}"
        self.logs = tmp_path.parent / f"dask-{self.port}.log"
        self.log = open(self.logs, "w")  # noqa: SIM115
        self.procs: list[subprocess.Popen] = []
        self.scheduler = self._start(
            [DASK, "scheduler", "--host", "127.0.0.1", "--port", str(self.port),
             "--no-dashboard"]
        )  # fmt: skip
        end = time.monotonic() + 60
        while time.monotonic() < end:
            try:
                socket.create_connection(("127.0.0.1", self.port), timeout=1).close()
                return
            except OSError:
                time.sleep(0.2)
        raise RuntimeError("the scheduler did not start")

    def _start(self, argv):
        env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
        proc = subprocess.Popen(argv, stdout=self.log, stderr=self.log, env=env)
        self.procs.append(proc)
        return proc

    def add_worker(self):
        worker = self._start(
            [DASK, "worker", self.address, "--no-nanny", "--nthreads", "1", "--no-dashboard",
             "--host", "127.0.0.1"]
        )  # fmt: skip
        client = distributed.Client(self.address, timeout="30s", set_as_default=False)
        try:
            client.wait_for_workers(len(self.procs) - 1, timeout=60)
        finally:
            client.close()
        return worker

    def close(self):
        for proc in self.procs:
            if proc.poll() is None:
                proc.kill()
            proc.wait(timeout=10)
        self.log.close()


@pytest.fixture
def cluster(tmp_path):
    c = Cluster(tmp_path)
    try:
        yield c
    finally:
        c.close()


@pytest.mark.slow
def test_a_scheduler_without_workers_fails_within_the_timeout(cluster, tmp_path):
    code, out, err, seconds = _robokin(
        tmp_path, "workspace", "planar_2r", "--dask", cluster.address, "--dask-timeout", "2",
    )  # fmt: skip
    _one_line(code, err)
    assert "no worker" in err
    assert list(tmp_path.iterdir()) == []


def _run_then_kill(tmp_path, victim, cluster):
    """Start a long reachability job on the cluster, kill ``victim`` once it runs; the result."""
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.Popen(
        [sys.executable, "-m", "robokin.cli", "reachability", "puma560", "--voxel", "0.04",
         "--orientations", "20", "--dask", cluster.address, "--dask-timeout", "3",
         "-o", "map.npz"],
        cwd=out, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    client = distributed.Client(cluster.address, timeout="30s", set_as_default=False)
    try:
        end = time.monotonic() + 240
        while time.monotonic() < end and proc.poll() is None:
            if any(client.processing().values()):  # tasks are running on the worker
                break
            time.sleep(0.2)
    finally:
        client.close()
    assert proc.poll() is None, proc.communicate()
    victim.send_signal(signal.SIGKILL)
    killed = time.monotonic()
    try:
        stdout, stderr = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the job still ran 60 s after its cluster lost a member")
    return proc.returncode, stderr, time.monotonic() - killed, out


@pytest.mark.slow
def test_the_only_worker_dying_mid_job_fails_the_job(cluster, tmp_path):
    worker = cluster.add_worker()
    code, err, seconds, out = _run_then_kill(tmp_path, worker, cluster)
    _one_line(code, err)
    assert "lost the Dask workers" in err or "failed on the Dask cluster" in err, err
    assert seconds < 3 + 40  # the loss is noticed by Dask timeouts, slower on a loaded machine
    assert list(out.iterdir()) == []


@pytest.mark.slow
def test_the_scheduler_dying_mid_job_fails_the_job(cluster, tmp_path):
    cluster.add_worker()
    code, err, seconds, out = _run_then_kill(tmp_path, cluster.scheduler, cluster)
    _one_line(code, err)
    assert "lost the Dask scheduler" in err or "scheduler-connection-lost" in err, err
    assert seconds < 3 + 50  # the loss is noticed by Dask timeouts, slower on a loaded machine
    assert list(out.iterdir()) == []
