"""Port selection: take the preferred port when it is free, else let the kernel pick one.

A server we start ourselves gets a socket already listening (`listener`), so no other process can take its
port between the choice and the bind; one started by another program (Mosquitto, Redis) gets a port number
(`pick_port`) and binds it itself."""

from __future__ import annotations

import socket


def port_free(port: int, host: str = "127.0.0.1") -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError:
            return False
    return True


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def pick_port(preferred: int, taken: set[int], host: str = "127.0.0.1") -> int:
    """The preferred port if free and unclaimed, else any free one; the result is added to `taken`."""
    port = preferred if preferred and preferred not in taken and port_free(preferred, host) else 0
    while not port or port in taken:
        port = free_port(host)
    taken.add(port)
    return port


LISTEN_BACKLOG = 2048
"""Connections the kernel queues while a service starts or restarts (uvicorn's own default) [1]."""


def listener(preferred: int, taken: set[int], host: str = "127.0.0.1") -> socket.socket:
    """A TCP socket listening on `host`: on the preferred port if it is free and unclaimed, else on one the
    kernel picks; its port is added to `taken`. Its holder passes it to each start of the server, so
    clients queue through a restart instead of being refused."""
    first = preferred if preferred and preferred not in taken else 0
    while True:
        sock = _listening(host, first)
        first = 0
        if sock is None:
            continue
        port = int(sock.getsockname()[1])
        if port in taken:  # the kernel picked a port another of our servers is yet to bind
            sock.close()
            continue
        taken.add(port)
        return sock


def _listening(host: str, port: int) -> socket.socket | None:
    """A socket listening on host:port, or None if that port is in use (a kernel-picked one never is)."""
    sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))
        sock.listen(LISTEN_BACKLOG)
    except OSError:
        sock.close()
        if port == 0:
            raise
        return None
    return sock
