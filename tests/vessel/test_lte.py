"""The LTE emulator: latency within its profile, order kept, blackouts cut and refuse connections."""

from __future__ import annotations

import socket
import threading
import time

from wow_vessel.sim.lte import LteEmulator, LteProfile, LteThread


def _echo_server() -> tuple[socket.socket, int]:
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen()

    def serve() -> None:
        while True:
            try:
                conn, _ = srv.accept()
            except OSError:
                return
            threading.Thread(target=_echo, args=(conn,), daemon=True).start()

    threading.Thread(target=serve, daemon=True).start()
    return srv, srv.getsockname()[1]


def _echo(conn: socket.socket) -> None:
    with conn:
        while data := conn.recv(4096):
            conn.sendall(data)


def _dead(conn: socket.socket) -> bool:
    """True when the peer has closed or reset the connection."""
    try:
        conn.sendall(b"y")
        return conn.recv(1) == b""
    except OSError:
        return True


def test_round_trips_take_two_one_way_latencies_and_keep_order() -> None:
    srv, port = _echo_server()
    profile = LteProfile(latency_min_s=0.08, latency_max_s=0.12, jitter_s=0.0, loss=0.0)
    with (
        LteThread(LteEmulator(("127.0.0.1", port), profile)) as lte,
        socket.create_connection(("127.0.0.1", lte.port)) as c,
    ):
        rtts = []
        for i in range(5):
            t0 = time.monotonic()
            c.sendall(f"ping-{i};".encode())
            got = b""
            while not got.endswith(b";"):
                got += c.recv(100)
            rtts.append(time.monotonic() - t0)
            assert got == f"ping-{i};".encode()
    srv.close()
    assert min(rtts) >= 0.16 and max(rtts) < 0.4


def test_a_blackout_cuts_open_links_and_refuses_new_ones_until_it_ends() -> None:
    srv, port = _echo_server()
    t0 = time.monotonic()
    window = (0.4, 1.2)
    profile = LteProfile(latency_min_s=0.0, latency_max_s=0.01, jitter_s=0.0, loss=0.0, blackouts=(window,))
    lte_clock = lambda: time.monotonic() - t0  # noqa: E731
    with LteThread(LteEmulator(("127.0.0.1", port), profile, clock=lte_clock)) as lte:
        c = socket.create_connection(("127.0.0.1", lte.port))
        c.sendall(b"x")
        assert c.recv(1) == b"x"
        time.sleep(0.6)  # inside the window: the open connection was cut
        c.settimeout(1)
        assert _dead(c)
        c.close()
        with socket.create_connection(("127.0.0.1", lte.port)) as refused:
            refused.settimeout(1)
            assert refused.recv(1) == b""  # closed at once
        time.sleep(0.8)  # after the window: connections work again
        with socket.create_connection(("127.0.0.1", lte.port)) as again:
            again.sendall(b"z")
            assert again.recv(1) == b"z"
        assert lte.cuts >= 1 and lte.refused >= 1
    srv.close()


def test_a_cut_ordered_at_run_time_lasts_as_long_as_asked() -> None:
    srv, port = _echo_server()
    profile = LteProfile(latency_min_s=0.0, latency_max_s=0.01, jitter_s=0.0, loss=0.0)
    with LteThread(LteEmulator(("127.0.0.1", port), profile)) as lte:
        c = socket.create_connection(("127.0.0.1", lte.port))
        c.sendall(b"x")
        assert c.recv(1) == b"x"
        lte.cut_for(0.6)
        time.sleep(0.2)
        c.settimeout(1)
        assert _dead(c)
        c.close()
        time.sleep(0.6)
        with socket.create_connection(("127.0.0.1", lte.port)) as again:
            again.sendall(b"z")
            assert again.recv(1) == b"z"
    srv.close()
