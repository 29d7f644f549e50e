"""Hardware-in-the-loop contracts: the bus stand-ins of ``wow-vessel hil`` and what it scores.

On the boat the drivers talk to kernel devices (spidev, i2c-dev, a GPIO chip). In the emulator those
device files are Unix sockets answering the same transfers from the simulated hull, one JSON line per
transfer each way. Only the transport differs: the driver code above it is the boat's.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from wow_proto.base import WowModel

Byte = Annotated[int, Field(ge=0, le=255)]


class SpiTransfer(WowModel):
    """spidev ``xfer2``: the bytes clocked out; the reply holds as many clocked in."""

    op: Literal["xfer2"] = "xfer2"
    data: list[Byte] = Field(max_length=4096, description="Bytes clocked out [1; 0–255 each]")


class SpiWrite(WowModel):
    """spidev ``writebytes2``: bytes out, nothing read (the LED strips)."""

    op: Literal["write"] = "write"
    data_hex: str = Field(max_length=65536, pattern=r"^([0-9a-f]{2})*$")


class I2cRead(WowModel):
    """smbus2 ``read_i2c_block_data``."""

    op: Literal["i2c_read"] = "i2c_read"
    address: int = Field(ge=0, le=0x7F, description="7-bit device address [1]")
    reg: Byte = Field(description="Register number [1]")
    length: int = Field(ge=1, le=32, description="Bytes to read [1]")


class I2cWrite(WowModel):
    """smbus2 ``write_i2c_block_data``."""

    op: Literal["i2c_write"] = "i2c_write"
    address: int = Field(ge=0, le=0x7F, description="7-bit device address [1]")
    reg: Byte = Field(description="Register number [1]")
    data: list[Byte] = Field(max_length=32, description="Bytes written [1; 0–255 each]")


class GpioSet(WowModel):
    """A libgpiod output line set active or inactive."""

    op: Literal["gpio_set"] = "gpio_set"
    line: int = Field(ge=0, le=511, description="Line offset on the chip [1]")
    active: bool


BusRequest = Annotated[SpiTransfer | SpiWrite | I2cRead | I2cWrite | GpioSet, Field(discriminator="op")]


class BusRequestEnvelope(WowModel):
    """One request line on a stand-in socket."""

    request: BusRequest


class BusReply(WowModel):
    """One reply line: the bytes read, or the error the kernel driver would have raised."""

    data: list[Byte] = Field(default_factory=list, description="Bytes read [1; 0–255 each]")
    errno: int | None = Field(default=None, description="An OSError errno (121 EREMOTEIO: an I²C NACK) [1]")
    error: str | None = Field(default=None, max_length=200)


class HilScore(WowModel):
    """What a HIL run measured against ground truth, printed and written as JSON."""

    scenario: str
    show_s: float = Field(description="Show seconds scored [s; show time]")
    samples: int = Field(description="Ground-truth samples scored, 10 Hz [1]")
    pos_rmse_m: float = Field(description="Position RMSE against the show [m]")
    heading_rmse_deg: float = Field(description="Heading RMSE against the show [°]")
    max_pos_err_m: float = Field(description="Largest position error [m]")
    ubx_frames: int = Field(description="UBX frames sent to the receiver's port [1]")
    rtcm_frames: int = Field(description="RTCM3 frames the receiver got from the agent [1]")
    pwm_reads: int = Field(description="Thrust readings taken from the PWM tree [1]")
    faults_seen: list[str] = Field(default_factory=list, description="Device faults the agent reported")
