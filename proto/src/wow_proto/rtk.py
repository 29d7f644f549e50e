"""RTK corrections: RTCM3 frames relayed from a base station or NTRIP caster to the fleet."""

from __future__ import annotations

from pydantic import Field, field_validator
from pyrtcm.rtcmhelpers import calc_crc24q

from wow_proto.base import WowModel
from wow_proto.timebase import GpsTime

RTCM3_PREAMBLE = 0xD3


def crc24q(data: bytes) -> int:
    """The CRC-24Q checksum that closes every RTCM3 frame (pyrtcm's)."""
    return int(calc_crc24q(data))


def rtcm3_frame(payload: bytes) -> bytes:
    """Wrap a message body in RTCM3 framing (preamble, 10-bit length, CRC-24Q)."""
    if len(payload) > 1023:
        raise ValueError("RTCM3 payload is at most 1023 bytes")
    head = bytes([RTCM3_PREAMBLE, (len(payload) >> 8) & 0x03, len(payload) & 0xFF])
    crc = crc24q(head + payload)
    return head + payload + crc.to_bytes(3, "big")


def split_rtcm3(data: bytes) -> list[bytes]:
    """Split a buffer of back-to-back RTCM3 frames; raise ValueError on any framing or CRC fault."""
    frames: list[bytes] = []
    pos = 0
    while pos < len(data):
        if data[pos] != RTCM3_PREAMBLE or len(data) - pos < 6:
            raise ValueError(f"no RTCM3 frame at byte {pos}")
        length = ((data[pos + 1] & 0x03) << 8) | data[pos + 2]
        end = pos + 3 + length + 3
        if end > len(data):
            raise ValueError(f"truncated RTCM3 frame at byte {pos}")
        frame = data[pos:end]
        if crc24q(frame[:-3]) != int.from_bytes(frame[-3:], "big"):
            raise ValueError(f"RTCM3 CRC mismatch at byte {pos}")
        frames.append(frame)
        pos = end
    return frames


class RtkCorrection(WowModel):
    seq: int = Field(ge=0, description="Relay sequence number [1]")
    gps_time_s: GpsTime
    source: str = Field(min_length=1, max_length=64, description="Mountpoint or base station name")
    rtcm: bytes = Field(
        min_length=6, max_length=16384, description="Back-to-back RTCM3 frames [bytes; base64]"
    )

    @field_validator("rtcm")
    @classmethod
    def _valid_frames(cls, value: bytes) -> bytes:
        split_rtcm3(value)
        return value
