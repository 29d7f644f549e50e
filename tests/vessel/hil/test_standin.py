"""The bus stand-ins' wire: a bad request line gets EINVAL back; a NACK comes back as the kernel's errno."""

from __future__ import annotations

import errno

from wow_proto.hil import BusReply
from wow_vessel.hil.registers import Ina226Model, PackState
from wow_vessel.hil.servers import answer, i2c_handler


def test_malformed_and_wrong_requests_are_answered_not_dropped() -> None:
    handler = i2c_handler(Ina226Model(PackState()))
    for line in (b"", b"{", b'{"request": {"op": "xfer2", "data": [256]}}', b'{"request": {"op": "bogus"}}'):
        assert answer(handler, line).errno == errno.EINVAL
    spi_on_i2c = answer(handler, b'{"request": {"op": "xfer2", "data": [1, 2]}}')
    assert spi_on_i2c.errno == errno.EINVAL


def test_the_ina226_answers_its_ids_and_nacks_other_addresses_and_when_dead() -> None:
    state = PackState(volts=15.0)
    handler = i2c_handler(Ina226Model(state))
    ids = answer(handler, b'{"request": {"op": "i2c_read", "address": 64, "reg": 254, "length": 2}}')
    assert ids == BusReply(data=[0x54, 0x49])
    other = answer(handler, b'{"request": {"op": "i2c_read", "address": 65, "reg": 2, "length": 2}}')
    assert other.errno == errno.EREMOTEIO
    state.nack = True
    dead = answer(handler, b'{"request": {"op": "i2c_read", "address": 64, "reg": 2, "length": 2}}')
    assert dead.errno == errno.EREMOTEIO
