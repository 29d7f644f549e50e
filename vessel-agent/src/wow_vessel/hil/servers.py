"""The bus stand-ins' sockets: one thread answering every SPI, I²C and GPIO transfer of the boat.

Each request line is a wow_proto.hil request; the reply carries the bytes or the errno the kernel driver
would raise. A line that is not a valid request gets EINVAL back, never a dropped connection.
"""

from __future__ import annotations

import errno
import logging
import selectors
import socket
import threading
from collections.abc import Callable
from pathlib import Path

from pydantic import ValidationError
from wow_proto.hil import (
    BusReply,
    BusRequest,
    BusRequestEnvelope,
    GpioSet,
    I2cRead,
    I2cWrite,
    SpiTransfer,
    SpiWrite,
)

from wow_vessel.hil.registers import Ina226Model

log = logging.getLogger(__name__)
Handler = Callable[[BusRequest], list[int]]


def spi_handler(
    xfer: Callable[[list[int]], list[int]], sink: Callable[[bytes], None] | None = None
) -> Handler:
    def handle(req: BusRequest) -> list[int]:
        if isinstance(req, SpiTransfer):
            return xfer(req.data)
        if isinstance(req, SpiWrite) and sink is not None:
            sink(bytes.fromhex(req.data_hex))
            return []
        raise OSError(errno.EINVAL, f"{req.op} on an SPI device")

    return handle


def i2c_handler(model: Ina226Model) -> Handler:
    def handle(req: BusRequest) -> list[int]:
        if isinstance(req, I2cRead):
            return model.read(req.address, req.reg, req.length)
        if isinstance(req, I2cWrite):
            model.write(req.address, req.reg, req.data)
            return []
        raise OSError(errno.EINVAL, f"{req.op} on an I²C bus")

    return handle


def gpio_handler(lines: dict[int, bool]) -> Handler:
    def handle(req: BusRequest) -> list[int]:
        if not isinstance(req, GpioSet):
            raise OSError(errno.EINVAL, f"{req.op} on a GPIO chip")
        lines[req.line] = req.active
        return []

    return handle


def answer(handler: Handler, line: bytes) -> BusReply:
    try:
        req = BusRequestEnvelope.model_validate_json(line).request
    except ValidationError as exc:
        return BusReply(errno=errno.EINVAL, error=f"not a bus request: {exc.error_count()} errors")
    try:
        return BusReply(data=handler(req))
    except OSError as exc:
        return BusReply(errno=exc.errno or errno.EIO, error=(exc.strerror or str(exc))[:200])


class StandInServer:
    """Listens on every socket path given; serves all connections from one selector thread."""

    def __init__(self, handlers: dict[Path, Handler]) -> None:
        self._sel = selectors.DefaultSelector()
        self._listeners: list[socket.socket] = []
        for path, handler in handlers.items():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.unlink(missing_ok=True)
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.bind(str(path))
            s.listen()
            s.setblocking(False)
            self._sel.register(s, selectors.EVENT_READ, (handler, None))
            self._listeners.append(s)
        self._paths = list(handlers)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, daemon=True, name="hil-buses")
        self.requests = 0

    def start(self) -> None:
        self._thread.start()

    def _serve(self) -> None:
        while not self._stop.is_set():
            for key, _ in self._sel.select(timeout=0.1):
                handler, buf = key.data
                sock: socket.socket = key.fileobj  # type: ignore[assignment]
                if buf is None:
                    conn, _ = sock.accept()
                    conn.setblocking(False)
                    self._sel.register(conn, selectors.EVENT_READ, (handler, bytearray()))
                else:
                    self._read(sock, handler, buf)

    def _read(self, conn: socket.socket, handler: Handler, buf: bytearray) -> None:
        try:
            data = conn.recv(65536)
        except OSError:
            data = b""
        if not data:
            self._sel.unregister(conn)
            conn.close()
            return
        buf += data
        while (end := buf.find(b"\n")) >= 0:
            line = bytes(buf[:end])
            del buf[: end + 1]
            self.requests += 1
            conn.setblocking(True)
            conn.sendall(answer(handler, line).model_dump_json().encode() + b"\n")
            conn.setblocking(False)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2)
        for key in list(self._sel.get_map().values()):
            key.fileobj.close()  # type: ignore[union-attr]
        for p in self._paths:
            p.unlink(missing_ok=True)
