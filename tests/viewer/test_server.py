"""The live server: 127.0.0.1 only, free or given port, clean shutdown, CLI Ctrl-C."""

import os
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

from robokin.viewer.scene import Scene
from robokin.viewer.server import PortInUse, ViewerServer


def _other_addresses():
    """This machine's non-loopback IPv4 addresses (from `hostname -I`, then the resolver)."""
    found = set()
    try:
        out = subprocess.run(["hostname", "-I"], capture_output=True, text=True, timeout=5)
        found.update(a for a in out.stdout.split() if re.fullmatch(r"[\d.]+", a))
    except (OSError, subprocess.SubprocessError):
        pass
    try:
        for info in socket.getaddrinfo(socket.gethostname(), None, socket.AF_INET):
            found.add(info[4][0])
    except OSError:
        pass
    return sorted(a for a in found if not a.startswith("127."))


def _connects(host, port):
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.settimeout(2)
        return s.connect_ex((host, port)) == 0


@pytest.fixture()
def server():
    srv = ViewerServer(Scene(), port=None)
    yield srv
    srv.close()


def test_serves_the_page_on_loopback(server):
    assert server.url == f"http://127.0.0.1:{server.port}/"
    with urllib.request.urlopen(server.url, timeout=10) as resp:
        page = resp.read().decode()
    assert resp.status == 200 and "MeshCat.Viewer" in page and "viewer.connect(" in page


def test_listening_socket_is_bound_to_loopback(server):
    assert server._sock.getsockname() == ("127.0.0.1", server.port)


def test_not_reachable_on_other_addresses(server):
    others = _other_addresses()
    if not others:
        pytest.skip("this machine has no non-loopback IPv4 address to probe")
    # control: the probe can see a socket that listens on every interface
    with socket.socket() as any_if:
        any_if.bind(("0.0.0.0", 0))
        any_if.listen(1)
        assert _connects(others[0], any_if.getsockname()[1]), "probe cannot reach own address"
    assert _connects("127.0.0.1", server.port)
    for addr in others:
        assert not _connects(addr, server.port), f"viewer reachable on {addr}"


def test_port_in_use_is_a_clear_error(server):
    with pytest.raises(PortInUse, match=rf"port {server.port} on 127.0.0.1 is in use"):
        ViewerServer(Scene(), port=server.port)


def test_default_port_moves_on_when_taken(server):
    second = ViewerServer(Scene())
    try:
        assert second.port != server.port and _connects("127.0.0.1", second.port)
    finally:
        second.close()


def test_close_releases_the_port():
    srv = ViewerServer(Scene())
    port = srv.port
    srv.close()
    assert not _connects("127.0.0.1", port)
    assert not srv._thread.is_alive()


def _as_in_a_terminal():
    """Ctrl-C reaches a terminal's foreground job: undo an inherited SIG_IGN.

    A test run started in the background (CI harnesses, ``cmd &``) passes SIGINT
    ignored to its children, and Python then never raises KeyboardInterrupt.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.slow
def test_cli_ctrl_c_exits_cleanly(tmp_path):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "robokin.cli", "view", "planar_2r"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
        preexec_fn=_as_in_a_terminal,
    )
    try:
        line = proc.stdout.readline()
        m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        assert m, line + proc.stderr.read()
        port = int(m.group(1))
        assert _connects("127.0.0.1", port)
        time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=15)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 0, err
    assert "Traceback" not in err and "viewer stopped" in out
    assert not _connects("127.0.0.1", port)
