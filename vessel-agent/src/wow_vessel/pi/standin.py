"""The client side of the HIL's bus stand-ins: a device path that is a Unix socket, not a kernel device.

``wow-vessel hil`` puts sockets where the boat has /dev/spidevB.C, /dev/i2c-N and /dev/gpiochipN; these
classes give the drivers the same methods spidev, smbus2 and gpiod do, one request line and one reply
line per transfer (wow_proto.hil). A reply carrying an errno is raised as the OSError the kernel driver
would raise (an I²C NACK is EREMOTEIO), so the drivers' error paths are the boat's.
"""

from __future__ import annotations

import socket
import stat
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

TIMEOUT_S = 0.5
"""A transfer takes microseconds on the boat; an emulator that does not answer in this is gone."""


def is_socket(path: Path) -> bool:
    try:
        return stat.S_ISSOCK(path.stat().st_mode)
    except OSError:
        return False


class StandIn:
    """One connection to a stand-in socket; every method is one round trip."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._sock.settimeout(TIMEOUT_S)
        self._sock.connect(str(path))
        self._rx = self._sock.makefile("rb")

    def call(self, request: BusRequest) -> list[int]:
        line = BusRequestEnvelope(request=request).model_dump_json().encode() + b"\n"
        try:
            self._sock.sendall(line)
            raw = self._rx.readline()
        except OSError as exc:
            raise OSError(f"{self.path}: {exc}") from exc
        if not raw:
            raise OSError(f"{self.path}: the device went away")
        try:
            reply = BusReply.model_validate_json(raw)
        except ValidationError as exc:
            raise OSError(f"{self.path}: unreadable reply") from exc
        if reply.errno is not None:
            raise OSError(reply.errno, reply.error or "bus error")
        return reply.data

    def close(self) -> None:
        self._rx.close()
        self._sock.close()


class StandInSpi(StandIn):
    def xfer2(self, values: list[int]) -> list[int]:
        return self.call(SpiTransfer(data=list(values)))

    def writebytes2(self, values: bytes) -> None:
        self.call(SpiWrite(data_hex=bytes(values).hex()))


class StandInI2c(StandIn):
    def read_i2c_block_data(self, i2c_addr: int, register: int, length: int) -> list[int]:
        return self.call(I2cRead(address=i2c_addr, reg=register, length=length))

    def write_i2c_block_data(self, i2c_addr: int, register: int, data: list[int]) -> None:
        self.call(I2cWrite(address=i2c_addr, reg=register, data=list(data)))


class StandInGpio(StandIn):
    def __init__(self, path: Path, line: int) -> None:
        super().__init__(path)
        self.line = line

    def set(self, active: bool) -> None:
        self.call(GpioSet(line=self.line, active=active))
