"""The live viewer under abuse, in a real server process (``robokin view``).

Each test starts the server as its own process (with a low open-file limit
where the case needs it), attacks it from this process, and checks that the
page still answers quickly, the attack was refused with a short message, and
the server's memory stayed bounded.
"""

import json
import os
import resource
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import numpy as np
import pytest

from robokin.limits import MAX_ERROR_CHARS, WS_MAX_MESSAGE_BYTES

websocket = pytest.importorskip("websocket", reason="websocket-client (the test extra)")

WHEEL = """<robot name="wheel">
  <link name="base_link"/>
  <link name="a"><visual><geometry><box size="0.1 0.1 0.3"/></geometry></visual></link>
  <link name="tool0"/>
  <joint name="spin" type="revolute"><parent link="base_link"/><child link="a"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1e6" upper="1e6" effort="1" velocity="1"/></joint>
  <joint name="tip" type="fixed"><parent link="a"/><child link="tool0"/>
    <origin xyz="0.3 0 0"/></joint>
</robot>"""


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """``robokin view SOURCE --port P`` in a child process."""

    def __init__(self, source, nofile=None):
        self.port = _free_port()
        self.base = f"http://127.0.0.1:{self.port}"

        def limits():
            os.setpgrp()
            if nofile:
                resource.setrlimit(resource.RLIMIT_NOFILE, (nofile, nofile))

        code = "import sys; from robokin.cli.main import main; sys.exit(main(sys.argv[1:]))"
        self.proc = subprocess.Popen(
            [sys.executable, "-c", code, "view", str(source), "--port", str(self.port)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            preexec_fn=limits,
        )
        line = self.proc.stdout.readline()  # "viewer: URL (Ctrl-C to stop)"
        assert "viewer: http://127.0.0.1" in line, self.proc.stderr.read()[-2000:]

    def page_time(self, timeout=10.0):
        """Seconds until the page's response begins (raises if the page is not served)."""
        start = time.perf_counter()
        with urllib.request.urlopen(self.base + "/", timeout=timeout) as resp:
            answered = time.perf_counter() - start
            body = resp.read()
        assert resp.status == 200 and b"MeshCat.Viewer" in body
        return answered

    def rss_mb(self):
        with open(f"/proc/{self.proc.pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024
        return float("nan")

    def teach(self, timeout=10.0):
        return websocket.create_connection(
            f"ws://127.0.0.1:{self.port}/teach", origin=self.base, timeout=timeout
        )

    def stop(self):
        """SIGTERM, wait, and the server's stderr (idempotent)."""
        if self.proc.stderr.closed:
            return self.err
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(5)
        self.err = self.proc.stderr.read()
        self.proc.stdout.close()
        self.proc.stderr.close()
        return self.err


@pytest.fixture()
def planar():
    server = Server("planar_2r")
    yield server
    server.stop()


def _replies(ws, count, timeout=10.0):
    ws.settimeout(timeout)
    return [json.loads(ws.recv()) for _ in range(count)]


@pytest.mark.slow
def test_bad_messages_are_answered_with_short_errors(planar):
    ws = planar.teach()
    deep = "[" * 5000 + "]" * 5000
    bad = [
        deep,
        '{"type": "q", "q": ' + "[" * 5000 + "]" * 5000 + "}",
        "not json",
        "[1, 2]",
        '{"type": "q", "q": [NaN, 0.1]}',
        '{"type": "q", "q": [1e999, 0.1]}',
        '{"type": "q", "q": [0.1]}',
        '{"type": "q", "q": [0.1, 0.2, 0.3]}',
        '{"type": "q", "q": ["a", 0.1]}',
        '{"type": "jog", "id": 1, "q": [0.3, 0.8], "axis": "rz", "step": Infinity}',
        '{"type": "jog", "id": 2, "q": [0.3, 0.8], "axis": "x", "step": ' + "9" * 400 + "}",
        '{"type": "jog", "id": 3, "q": [0.3, 0.8], "axis": "x", "step": 1e306}',
        json.dumps(
            {
                "type": "jog",
                "id": 4,
                "q": [0.3, 0.8],
                "axis": "x",
                "step": 0.01,
                "frame": "f" * 60_000,
            }
        ),
        json.dumps({"type": "explode"}),
    ]
    for message in bad:
        ws.send(message)
    replies = _replies(ws, len(bad))
    for message, reply in zip(bad, replies, strict=True):
        assert reply["type"] in ("error", "jog"), reply
        assert reply.get("q") is None, (message[:80], reply)
        assert 0 < len(reply["message"]) <= MAX_ERROR_CHARS, reply
    ws.send(json.dumps({"type": "jog", "id": 9, "q": [0.3, 0.8], "axis": "x", "step": 0.002}))
    (good,) = _replies(ws, 1)
    assert good["id"] == 9 and good["message"] is None and len(good["q"]) == 2
    ws.close()
    err = planar.stop()
    assert "Traceback" not in err and "RecursionError" not in err, err[-2000:]


@pytest.mark.slow
def test_oversized_message_closes_only_that_socket(planar):
    ws = planar.teach()
    ws.send("[" + " " * (WS_MAX_MESSAGE_BYTES + 10) + "]")
    ws.settimeout(10)
    with pytest.raises((websocket.WebSocketConnectionClosedException, ConnectionError)):
        for _ in range(3):  # the close frame, then nothing
            ws.recv()
            ws.send('{"type": "q", "q": [0.1, 0.1]}')
    assert planar.page_time() < 2.0


@pytest.mark.slow
def test_huge_jog_step_is_refused_at_once(tmp_path):
    urdf = tmp_path / "wheel.urdf"
    urdf.write_text(WHEEL)
    server = Server(urdf)
    try:
        ws = server.teach()
        start = time.perf_counter()
        ws.send(json.dumps({"type": "jog", "id": 1, "q": [0.0], "axis": "rz", "step": 1e6}))
        (reply,) = _replies(ws, 1, timeout=20)
        print(f"\njog step 1e6 refused in {(time.perf_counter() - start) * 1000:.0f} ms")
        assert time.perf_counter() - start < 5.0
        assert reply["q"] is None and "step" in reply["message"]
        assert server.page_time() < 2.0
        ws.close()
    finally:
        server.stop()


@pytest.mark.slow
def test_flood_and_many_sockets_leave_the_page_answering(planar):
    sockets = [planar.teach() for _ in range(50)]
    flood = json.dumps({"type": "q", "q": [0.3, 0.8]})
    jog = json.dumps({"type": "jog", "id": 1, "q": [0.3, 0.8], "axis": "x", "step": 0.05})
    sockets[0].send(jog)  # the first jog loads and compiles the solver (seconds, once)
    assert _replies(sockets[0], 1, timeout=60)[0]["message"] is None
    time.sleep(0.5)
    idle = max(planar.page_time() for _ in range(5))  # this machine's own delay
    before = planar.rss_mb()
    for i in range(10_000):
        sockets[0].send(jog if i % 10 == 0 else flood)
    times = [planar.page_time() for _ in range(5)]
    for i in range(2_000):  # and the others join in while the page is fetched
        sockets[1 + i % 49].send(flood)
        if i % 400 == 0:
            times.append(planar.page_time())
    times += [planar.page_time() for _ in range(5)]
    grown = planar.rss_mb() - before
    for ws in sockets:
        ws.close()
    typical, worst = float(np.median(times)), max(times)
    print(
        f"\nflood: page {typical * 1000:.0f} ms median, {worst * 1000:.0f} ms worst of "
        f"{len(times)} ({idle * 1000:.0f} ms idle), +{grown:.0f} MB"
    )
    # the median, not the worst: one fetch can wait behind a jog holding the GIL (the
    # worst measured 52-143 ms on this 2-core machine; docs/security.md)
    assert typical < idle + 0.1, f"page took {typical * 1000:.0f} ms ({idle * 1000:.0f} ms idle)"
    assert grown < 100, f"server grew by {grown:.0f} MB"


PRODUCER = """
import sys, numpy as np
from robokin.viewer import scene_for, serve
scene, arm = scene_for("planar_2r", labels=False)
server = serve(scene, port=int(sys.argv[1]), block=False, announce=print)
sys.stdout.flush()
sys.stdin.readline()
for k in range(int(sys.argv[2])):  # what arm.display(q) tells the teach sockets
    for listener in list(scene.q_listeners):
        listener(arm, np.array([0.3, 0.8]) + 1e-6 * k)
print("done", flush=True)
sys.stdin.readline()
"""


def _never_reading(port, path):
    """A websocket on ``path`` that never reads (tiny receive buffer)."""
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    s.connect(("127.0.0.1", port))
    s.sendall(
        (
            f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
            f"Origin: http://127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
            "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"
        ).encode()
    )
    return s


def _script_server(code: str, *args: str) -> Server:
    """A Server running ``python -c code PORT ARGS`` (a script that serves a scene itself)."""
    port = _free_port()
    proc = subprocess.Popen(
        [sys.executable, "-c", code, str(port), *args],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    if "viewer: http://127.0.0.1" not in proc.stdout.readline():
        proc.kill()
        pytest.fail(f"the script did not serve: {proc.stderr.read()[-2000:]}")
    server = Server.__new__(Server)
    server.proc, server.port, server.base = proc, port, f"http://127.0.0.1:{port}"
    return server


@pytest.mark.slow
def test_sockets_that_never_read_are_bounded():
    """20 teach sockets that never read, and Python shows 20,000 configurations (400k messages)."""
    server = _script_server(PRODUCER, "20000")
    proc, port = server.proc, server.port
    readers = []
    try:
        readers = [_never_reading(port, "/teach") for _ in range(20)]
        time.sleep(1.0)
        before = server.rss_mb()
        proc.stdin.write("go\n")
        proc.stdin.flush()
        assert proc.stdout.readline().strip() == "done"
        time.sleep(1.0)
        grown = server.rss_mb() - before
        print(f"\nnever-reading sockets: +{grown:.0f} MB ({before:.0f} MB before)")
        assert server.page_time() < 2.0
        assert grown < 100, f"server grew by {grown:.0f} MB"
    finally:
        for s in readers:
            s.close()
        proc.kill()
        proc.communicate(timeout=10)


@pytest.mark.slow
def test_socket_count_is_capped(planar):
    from robokin.limits import MAX_WEBSOCKETS

    sockets = [planar.teach() for _ in range(MAX_WEBSOCKETS)]
    extra = planar.teach()
    extra.settimeout(10)
    with pytest.raises((websocket.WebSocketConnectionClosedException, ConnectionError)):
        extra.recv()
        extra.recv()
    assert extra.close_status if hasattr(extra, "close_status") else True
    assert planar.page_time() < 2.0
    for ws in sockets:
        ws.close()


@pytest.mark.slow
def test_half_open_requests_do_not_lock_out_a_real_one():
    server = Server("planar_2r", nofile=1024)
    half_open = []
    try:
        for _ in range(1100):
            s = socket.create_connection(("127.0.0.1", server.port), timeout=10)
            s.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n")  # the head never ends
            half_open.append(s)
        answered = server.page_time(timeout=20)
        print(f"\n1100 half-open requests: page in {answered * 1000:.0f} ms")
        assert answered < 5.0
    finally:
        for s in half_open:
            s.close()
        err = server.stop()
    assert err.count("\n") <= 5, err[-2000:]
    assert "Traceback" not in err, err[-2000:]


BIG_PAGE = """
import sys, numpy as np
from robokin.viewer import scene_for, serve
scene, arm = scene_for("planar_2r", labels=False)
arm.add_points(np.random.default_rng(0).uniform(-1, 1, (1_000_000, 3)))  # a ~32 MB page
server = serve(scene, port=int(sys.argv[1]), block=False, announce=print)
print(len(scene.window.get_scene()), flush=True)
sys.stdin.readline()
"""


@pytest.mark.slow
def test_clients_that_never_read_a_big_page_share_one_copy():
    server = _script_server(BIG_PAGE)
    proc, port = server.proc, server.port
    readers = []
    try:
        size = int(proc.stdout.readline())
        assert size > 20e6
        server.page_time(timeout=60)  # one client that reads: the page is built
        time.sleep(1.0)
        before = server.rss_mb()
        for _ in range(6):
            s = socket.socket()
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
            s.connect(("127.0.0.1", port))
            s.sendall(f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
            readers.append(s)
        time.sleep(3.0)
        grown = server.rss_mb() - before
        print(f"\n6 clients never reading a {size / 1e6:.0f} MB page: +{grown:.0f} MB")
        assert grown < size / 1e6, f"server grew by {grown:.0f} MB"
    finally:
        for s in readers:
            s.close()
        proc.kill()
        proc.communicate(timeout=10)
