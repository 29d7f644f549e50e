"""Port selection: take the preferred port when it is free, else let the kernel pick one."""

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
