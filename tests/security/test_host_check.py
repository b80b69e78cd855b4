"""The live server answers only loopback Host values (no DNS rebinding)."""

from __future__ import annotations

import http.client

import pytest

pytest.importorskip("meshcat")

from robokin.viewer.scene import Scene  # noqa: E402
from robokin.viewer.server import ViewerServer, host_allowed  # noqa: E402


@pytest.fixture(scope="module")
def server():
    srv = ViewerServer(Scene(), port=None)
    yield srv
    srv.close()


def status(server, path: str, host: str | None, headers: dict | None = None) -> int:
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
    try:
        all_headers = dict(headers or {})
        if host is not None:
            all_headers["Host"] = host
            conn.request("GET", path, headers=all_headers)
        else:
            conn.putrequest("GET", path, skip_host=True)
            for k, v in all_headers.items():
                conn.putheader(k, v)
            conn.endheaders()
        return conn.getresponse().status
    finally:
        conn.close()


@pytest.mark.parametrize("name", ["127.0.0.1", "localhost", "[::1]", "LOCALHOST"])
def test_loopback_hosts_are_served(server, name):
    assert status(server, "/", name) == 200
    assert status(server, "/", f"{name}:{server.port}") == 200


@pytest.mark.parametrize(
    "host",
    [
        "evil.example",
        "evil.example:{port}",
        "127.0.0.1.evil.example",
        "localhost.evil.example:{port}",
        "127.0.0.2:{port}",
        "localhost:1",
        "0.0.0.0:{port}",
        "[::ffff:127.0.0.1]:{port}",
        "",
    ],
)
def test_other_hosts_are_refused(server, host):
    assert status(server, "/", host.format(port=server.port)) == 403


def test_missing_host_is_refused(server):
    assert status(server, "/", None) in (400, 403)


def test_websocket_with_a_foreign_host_is_refused(server):
    upgrade = {
        "Upgrade": "websocket",
        "Connection": "Upgrade",
        "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ==",
        "Sec-WebSocket-Version": "13",
        "Origin": f"http://127.0.0.1:{server.port}",
    }
    assert status(server, "/ws", "evil.example", upgrade) == 403
    assert status(server, "/ws", f"127.0.0.1:{server.port}", upgrade) == 101


def test_host_allowed_is_exact():
    assert host_allowed("127.0.0.1:7000", 7000) and host_allowed("[::1]", 7000)
    assert not host_allowed("127.0.0.1:7001", 7000) and not host_allowed(None, 7000)
