"""A server we start gets its socket already listening: on the port it prefers when that is free, else on
another, never one claimed or in use."""

from __future__ import annotations

import socket

from wow_cli.stack.ports import free_port, listener


def _port(sock: socket.socket) -> int:
    return int(sock.getsockname()[1])


def test_the_preferred_port_when_free_and_unclaimed() -> None:
    preferred, taken = free_port(), set[int]()
    with listener(preferred, taken) as sock:
        assert _port(sock) == preferred and taken == {preferred}
        # It accepts at once: a client that calls before the server's first start waits in the backlog.
        with socket.create_connection(("127.0.0.1", preferred), timeout=2):
            pass


def test_another_port_when_the_preferred_one_is_claimed_or_in_use() -> None:
    claimed = free_port()
    with listener(claimed, {claimed}) as sock:
        assert _port(sock) != claimed
    with socket.socket() as squatter:
        squatter.bind(("127.0.0.1", 0))
        squatter.listen()
        busy, taken = _port(squatter), set[int]()
        with listener(busy, taken) as sock:
            assert _port(sock) != busy and taken == {_port(sock)}


def test_no_two_listeners_share_a_port() -> None:
    taken: set[int] = set()
    socks = [listener(0, taken) for _ in range(20)]
    try:
        assert len({_port(s) for s in socks}) == 20 == len(taken)
    finally:
        for s in socks:
            s.close()
