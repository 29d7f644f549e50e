"""The render cache: a track built once is read back as it was stored, and a left-out one stays left out."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench import rhythm_set
from bench.rhythm_set import CacheEntry, Track


def test_a_track_round_trips_and_a_left_out_one_is_remembered(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(rhythm_set, "CACHE", tmp_path / "cache")
    entry = CacheEntry.of("tag:", b"body")
    assert entry.load() == (False, None) and (tmp_path / "cache").is_dir()
    track = Track("t", "lmms", str(entry.path("wav")), [0.5, 1.0], [0.5], [2], "2/4", 120.0, "steady")
    assert entry.store(track) is track
    assert entry.load() == (True, track)
    other = CacheEntry.of("tag:", b"other body")
    assert other.key != entry.key and other.store(None) is None
    assert other.load() == (True, None)
