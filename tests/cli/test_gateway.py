"""The gateway refuses an oversize body itself, before sending any of it on (the finding: through the
gateway a client had to send all 300 MB before it saw the 413)."""

from __future__ import annotations

import contextlib
import socketserver
import threading
from collections.abc import Iterator

from fastapi.testclient import TestClient
from wow_cli.gateway import GatewaySettings, create_app
from wow_cli.stack.ports import free_port

MB = 1024 * 1024


def _gateway(upstream_port: int | None = None) -> TestClient:
    """A gateway whose audio upstream takes 1 MB. By default that upstream is a closed port: a request
    that got as far as forwarding would be a 502."""
    settings = GatewaySettings(
        dev_mode=True,
        upstreams={"audio": f"http://127.0.0.1:{upstream_port or free_port()}"},
        body_limits_mb={"audio": 1},
        mqtt_url="",
        redis_url="",
    )
    return TestClient(create_app(settings))


def test_a_declared_oversize_body_is_refused_at_once() -> None:
    with _gateway() as gw:
        resp = gw.post("/api/audio/v1/audio", content=b"x" * (2 * MB))
        assert resp.status_code == 413 and resp.headers["content-type"].startswith("application/problem+json")
        assert gw.post("/api/audio/v1/audio", content=b"x" * 1000).status_code == 502  # small ones go on


class _Sink(socketserver.BaseRequestHandler):
    """An upstream that reads whatever it is sent and never answers."""

    def handle(self) -> None:
        self.request.settimeout(5)
        with contextlib.suppress(OSError):
            while self.request.recv(65536):
                pass


def test_a_chunked_oversize_body_is_cut_off() -> None:
    def chunks() -> Iterator[bytes]:
        for _ in range(40):
            yield b"x" * (64 * 1024)

    server = socketserver.ThreadingTCPServer(("127.0.0.1", 0), _Sink)
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        with _gateway(server.server_address[1]) as gw:
            resp = gw.post("/api/audio/v1/audio", content=chunks())
            assert resp.status_code == 413, resp.text
    finally:
        server.shutdown()
        server.server_close()
