"""The show file: round trip, integrity, sampling and the size bound."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_proto.examples import show_file
from wow_proto.show_codec import ShowIntegrityError, content_hash, decode_show, encode_show
from wow_proto.show_sampler import Show

from tests.proto.show_factory import circling_show


def test_encode_decode_round_trip_is_byte_identical() -> None:
    show = circling_show(3, 20.0)
    raw = encode_show(show)
    again = decode_show(raw)
    assert again == show
    assert encode_show(again) == raw
    assert again.header.content_hash == content_hash(show)


def test_any_change_breaks_the_hash() -> None:
    show = circling_show(2, 5.0)
    moved = show.model_copy(
        update={"header": show.header.model_copy(update={"duration_s": 5.0, "show_id": "x"})}
    )
    with pytest.raises(ShowIntegrityError, match="hash"):
        decode_show(encode_show(moved))


@pytest.mark.parametrize("cut", [0, 10, 1000, -5])
def test_truncated_or_garbage_files_are_refused(cut: int) -> None:
    raw = encode_show(circling_show(2, 5.0))
    with pytest.raises(ShowIntegrityError):
        decode_show(raw[:cut] if cut else b"not a show")


def test_sampler_is_exact_at_samples_and_clamps_outside() -> None:
    file = show_file()
    show = Show(file)
    s = show.state_at("vessel-01", 0.5)
    assert s.x_m == pytest.approx(-2.0 + 0.1, abs=1e-6)
    assert s.heading_rad == pytest.approx(np.pi / 2, abs=1e-6)
    before = show.state_at("vessel-01", -10.0)
    assert before.x_m == pytest.approx(-2.0, abs=1e-6)
    after = show.state_at("vessel-01", 99.0)
    assert after.x_m == pytest.approx(-1.8, abs=1e-6)
    assert show.state_at("vessel-01", 0.0).jet_on is False
    assert show.state_at("vessel-01", 0.2).jet_on is True


@settings(max_examples=60, deadline=None)
@given(st.floats(min_value=0.0, max_value=60.0))
def test_hermite_sampling_follows_the_circle_between_samples(t: float) -> None:
    show = Show(SHOW_60)
    m = show.motion_at("vessel-01", [t])
    r = np.hypot(m["x_m"][0], m["y_m"][0])
    assert r == pytest.approx(20.0, abs=2e-4)


SHOW_60 = circling_show(2, 60.0)


def test_24_vessel_5_minute_show_fits_the_size_bound() -> None:
    raw = encode_show(circling_show(24, 300.0))
    assert len(raw) <= 5 * 1024 * 1024, f"{len(raw) / 1e6:.2f} MB"


def test_header_refuses_duplicate_vessels() -> None:
    from pydantic import ValidationError

    file = show_file()
    with pytest.raises(ValidationError, match="unique"):
        file.header.model_validate({**file.header.model_dump(), "vessel_ids": ["a1", "a1"]})
