"""RTCM3 framing is checked before a correction is accepted."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import ValidationError
from wow_proto.rtk import RtkCorrection, crc24q, rtcm3_frame, split_rtcm3


def test_crc24q_known_vector() -> None:
    # CRC-24Q of the ASCII digits 1..9 (the customary check value).
    assert crc24q(b"123456789") == 0xCDE703


@given(st.lists(st.binary(min_size=1, max_size=300), min_size=1, max_size=5))
def test_frames_split_back(bodies: list[bytes]) -> None:
    frames = [rtcm3_frame(b) for b in bodies]
    assert split_rtcm3(b"".join(frames)) == frames


@given(st.binary(min_size=1, max_size=200), st.integers(min_value=0))
def test_any_flipped_byte_is_refused(body: bytes, where: int) -> None:
    frame = bytearray(rtcm3_frame(body))
    i = where % len(frame)
    frame[i] ^= 0x5A
    with pytest.raises(ValueError):  # noqa: PT011 - framing, length or CRC
        split_rtcm3(bytes(frame))


def test_model_refuses_garbage() -> None:
    with pytest.raises(ValidationError):
        RtkCorrection(seq=0, gps_time_s=1.0, source="b", rtcm=b"not rtcm at all")
