"""Zips from clients: every way zipfile fails on a damaged or foreign member is one ZipReadError."""

from __future__ import annotations

import io
import random
import zipfile

import pytest
from wow_proto.zips import ZipReadError, open_zip, read_member


def _zip() -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("show.json", b'{"version": 1, "swarm": {"drones": []}}' * 20)
        z.writestr("media/a.mp3", b"ID3" + bytes(range(256)) * 40)
    return buf.getvalue()


def test_every_member_of_a_whole_zip_reads() -> None:
    with open_zip(_zip()) as z:
        assert read_member(z, "media/a.mp3").startswith(b"ID3")
        with pytest.raises(KeyError):
            read_member(z, "missing")


def test_a_declared_size_past_the_limit_is_refused_before_unpacking() -> None:
    with pytest.raises(ZipReadError, match="at most 0 MiB"):
        open_zip(_zip(), max_unpacked_bytes=1000)


def test_damaged_bytes_anywhere_give_a_member_or_a_zip_read_error() -> None:
    """Before, a .skyc with such bytes raised zlib.error, EOFError, RuntimeError (encrypted) or
    NotImplementedError (a compression method, a zip version) out of the planner: 500s."""
    raw, rng, outcomes = _zip(), random.Random(2), set()
    for _ in range(3000):
        damaged = bytearray(raw)
        for _ in range(rng.randint(1, 4)):
            damaged[rng.randrange(len(damaged))] = rng.randrange(256)
        try:
            with open_zip(bytes(damaged)) as z:
                for name in z.namelist():
                    read_member(z, name)
            outcomes.add("read")
        except ZipReadError:
            outcomes.add("refused")
        except KeyError:
            outcomes.add("renamed")
    assert "refused" in outcomes
