"""The audio service over REST against the real Redis: upload, dedup, analysis, queries, bad input."""

from __future__ import annotations

import hashlib
import io
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import soundfile as sf
from fastapi.testclient import TestClient
from wow_audio.app import create_app
from wow_audio.settings import AudioSettings
from wow_kit.problems import PROBLEM_JSON

from tests.support.audio import write_click_track
from tests.support.auth import NO_AUTH, ROLE_TOKENS, VIEWER

pytestmark = pytest.mark.integration
TOKEN = {"Authorization": "Bearer test-token-123"}


def _settings(tmp_path: Path, redis_url: str, unique: str, **over: object) -> AudioSettings:
    base: dict[str, object] = {
        "dev_mode": True,
        "api_token": "test-token-123",
        **ROLE_TOKENS,
        "redis_url": redis_url,
        "mqtt_url": None,
        "data_dir": tmp_path / "data",
        "redis_prefix": f"wowtest-{unique}",
        "warm_up": False,
    }
    return AudioSettings(**(base | over))  # type: ignore[arg-type]


@pytest.fixture
def client(tmp_path: Path, redis_url: str, unique: str) -> Iterator[TestClient]:
    settings = _settings(tmp_path, redis_url, unique, max_upload_mb=2)
    with TestClient(create_app(settings), headers=VIEWER) as c:
        yield c


def _upload(client: TestClient, path: Path, name: str | None = None) -> tuple[int, dict[str, object]]:
    with path.open("rb") as fh:
        resp = client.post(
            "/v1/audio", files={"file": (name or path.name, fh, "application/octet-stream")}, headers=TOKEN
        )
    return resp.status_code, resp.json()


def _wait_ready(client: TestClient, audio_id: str, timeout_s: float = 120) -> dict[str, object]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        info = client.get(f"/v1/audio/{audio_id}").json()
        if info["status"] in ("ready", "failed"):
            return dict(info)
        time.sleep(0.1)
    raise AssertionError("analysis did not finish")


def test_upload_analyse_and_query(client: TestClient, tmp_path: Path) -> None:
    path = write_click_track(tmp_path / "click.flac", fmt="FLAC", duration_s=12.0, stereo=False)
    status, info = _upload(client, path)
    assert status == 201
    audio_id = str(info["audio_id"])
    again_status, again = _upload(client, path, name="renamed.flac")
    assert again_status == 200 and again["audio_id"] == audio_id
    ready = _wait_ready(client, audio_id)
    assert ready["status"] == "ready" and ready["tempo_bpm"] == pytest.approx(120, abs=0.5)
    beats = client.get(f"/v1/audio/{audio_id}/beats").json()
    assert len(beats["beats_s"]) >= 20 and beats["downbeats_s"]
    assert client.get(f"/v1/audio/{audio_id}/onsets").json()["onsets_s"]
    assert client.get(f"/v1/audio/{audio_id}/sections").json()["sections_s"][0] == 0.0
    wf = client.get(f"/v1/audio/{audio_id}/waveform", params={"level": 1}).json()
    assert wf["samples_per_bucket"] == 512 and len(wf["min"]) == len(wf["max"]) > 0
    assert client.get(f"/v1/audio/{audio_id}/waveform", params={"level": 30}).status_code == 422
    feats = client.get(f"/v1/audio/{audio_id}/features").json()
    packed = client.get(f"/v1/audio/{audio_id}/features", params={"format": "f32"}).json()
    assert set(feats["arrays"]) == set(packed["packed"]) and "band_bass" in feats["arrays"]
    assert len(feats["arrays"]["rms"]) == feats["n_frames"]


def test_the_player_gets_the_uploaded_bytes_with_ranges(client: TestClient, tmp_path: Path) -> None:
    path = write_click_track(tmp_path / "click.wav", fmt="WAV", duration_s=3.0, stereo=False)
    _, info = _upload(client, path)
    url = f"/v1/audio/{info['audio_id']}/file"
    whole = client.get(url)
    assert whole.status_code == 200 and whole.headers["content-type"] == "audio/wav"
    assert whole.content == path.read_bytes()
    part = client.get(url, headers={"Range": "bytes=100-199"})
    assert part.status_code == 206 and part.content == path.read_bytes()[100:200]
    assert client.get(f"/v1/audio/{'0' * 64}/file").status_code == 404


@pytest.mark.parametrize(
    ("container", "subtype"),
    [("AIFF", "PCM_16"), ("AIFF", "PCM_24"), ("AIFF", "FLOAT"), ("CAF", "PCM_24"), ("W64", "PCM_16")],
)
def test_an_aiff_master_is_kept_as_flac_with_every_sample(
    client: TestClient, tmp_path: Path, container: str, subtype: str
) -> None:
    """Logic and GarageBand bounce AIFF, which no browser plays: the store keeps the same samples as FLAC
    (integers bit for bit; float within 24-bit rounding), under the FLAC's own id, and dedups re-uploads."""
    rng = np.random.default_rng(1)
    samples = (rng.uniform(-0.9, 0.9, (44_100 * 2, 2)) * np.hanning(44_100 * 2)[:, None]).astype(np.float32)
    master = tmp_path / f"master.{container.lower()}"
    sf.write(str(master), samples, 44_100, format=container, subtype=subtype)
    status, info = _upload(client, master)
    assert status == 201 and info["format"] == "FLAC" and info["filename"] == "master.flac"
    kept = client.get(f"/v1/audio/{info['audio_id']}/file")
    assert kept.status_code == 200 and hashlib.sha256(kept.content).hexdigest() == info["audio_id"]
    assert info["size_bytes"] == len(kept.content)
    dtype = "float64" if subtype == "FLOAT" else "int32"
    got, rate = sf.read(io.BytesIO(kept.content), dtype=dtype)
    want, _ = sf.read(str(master), dtype=dtype)
    assert rate == 44_100 and got.shape == want.shape
    if subtype == "FLOAT":
        assert np.max(np.abs(got - want)) < 2**-22
    else:
        assert np.array_equal(got, want)
    again_status, again = _upload(client, master)  # the same AIFF again: the same FLAC, the same id
    assert again_status == 200 and again["audio_id"] == info["audio_id"]


def _ffmpeg(*args: str) -> None:
    import subprocess

    import imageio_ffmpeg

    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-loglevel", "error", "-y", *args], check=True)


def test_an_m4a_is_decoded_to_flac_on_the_beat_and_a_damaged_one_refused(
    client: TestClient, tmp_path: Path
) -> None:
    """AAC in MPEG-4 (what GarageBand and Apple Music write): decoded by ffmpeg with the encoder's priming
    cut, so the stored FLAC lines up with the source sample for sample, and analysed like any track."""
    source = write_click_track(tmp_path / "click.wav", fmt="WAV", duration_s=8.0, stereo=False)
    song = tmp_path / "song.m4a"
    _ffmpeg("-i", str(source), "-c:a", "aac", "-b:a", "192k", str(song))
    status, info = _upload(client, song)
    assert status == 201 and info["format"] == "FLAC" and info["filename"] == "song.flac", info
    kept = client.get(f"/v1/audio/{info['audio_id']}/file").content
    assert hashlib.sha256(kept).hexdigest() == info["audio_id"]
    got, _ = sf.read(io.BytesIO(kept), dtype="float32")
    want, _ = sf.read(str(source), dtype="float32")
    head = 44_100 * 2
    lag = int(np.argmax(np.correlate(got[:head], want[:head], "full"))) - (head - 1)
    assert lag == 0 and abs(len(got) - len(want)) < 64
    assert _wait_ready(client, str(info["audio_id"]))["tempo_bpm"] == pytest.approx(120, abs=0.5)

    damaged = tmp_path / "damaged.m4a"
    damaged.write_bytes(song.read_bytes()[:40] + bytes(4000))
    code, body = _upload(client, damaged)
    assert code == 422 and str(body["type"]).endswith("not-audio") and "m4a" in str(body["detail"]), body
    tmp = Path(client.app.state.audio.tmp_dir)  # type: ignore[attr-defined]
    assert not any(tmp.iterdir())  # nothing left of the refused upload or its decode


def test_band_peaks_and_custom_bands(client: TestClient, tmp_path: Path) -> None:
    path = write_click_track(tmp_path / "c.wav", duration_s=10.0, stereo=False, sr=22_050)
    _, info = _upload(client, path)
    audio_id = str(info["audio_id"])
    _wait_ready(client, audio_id)
    bass = client.get(f"/v1/audio/{audio_id}/bands/bass", params={"height": 0.3, "distance": 0.3}).json()
    peaks = np.array(bass["peaks_s"])
    assert len(peaks) >= 15
    assert np.all(np.abs(np.mod(peaks - 0.5 + 0.25, 0.5) - 0.25) < 0.03)
    custom = client.get(
        f"/v1/audio/{audio_id}/bands/custom", params={"lo": 4500, "hi": 5500, "height": 0.3, "distance": 0.3}
    ).json()
    hats = np.array(custom["peaks_s"])
    assert len(hats) >= 15 and np.all(np.abs(np.mod(hats - 0.75 + 0.25, 0.5) - 0.25) < 0.03)
    for params in ({"lo": 300, "hi": 100}, {"lo": 20000, "hi": 21000}, {}):
        resp = client.get(f"/v1/audio/{audio_id}/bands/custom", params=params)
        assert resp.status_code == 422 and resp.headers["content-type"].startswith(PROBLEM_JSON)
    assert client.get(f"/v1/audio/{audio_id}/bands/nope").status_code == 422


def test_bad_uploads_are_refused_and_nothing_is_stored(client: TestClient, tmp_path: Path) -> None:
    silent = tmp_path / "silent.wav"
    sf.write(str(silent), np.zeros((22_050, 1), np.float32), 22_050)
    text = tmp_path / "text.wav"
    text.write_text("not audio " * 500)
    empty = tmp_path / "empty.wav"
    empty.write_bytes(b"")
    good = write_click_track(tmp_path / "g.wav", duration_s=3.0, stereo=False, sr=22_050)
    cut = tmp_path / "cut.wav"
    cut.write_bytes(good.read_bytes()[:-5000])
    big = tmp_path / "big.wav"
    sf.write(
        str(big),
        np.random.default_rng(0).uniform(-0.5, 0.5, (600_000, 2)).astype(np.float32),
        44_100,
        subtype="FLOAT",
    )
    # Masters kept as FLAC are checked in the same decode that re-encodes them: refused, nothing is left.
    silent_aiff = tmp_path / "silent.aiff"
    sf.write(str(silent_aiff), np.zeros((22_050, 2), np.float32), 22_050, format="AIFF", subtype="PCM_24")
    cut_aiff = tmp_path / "cut.aiff"
    sf.write(str(cut_aiff), np.full((44_100, 2), 0.3, np.float32), 22_050, format="AIFF", subtype="PCM_16")
    cut_aiff.write_bytes(cut_aiff.read_bytes()[:-40_000])
    cut_w64 = tmp_path / "cut.w64"
    sf.write(str(cut_w64), np.full((44_100, 2), 0.3, np.float32), 22_050, format="W64", subtype="PCM_16")
    cut_w64.write_bytes(cut_w64.read_bytes()[:-40_000])
    nan_aiff = tmp_path / "nan.aiff"
    bad = np.full((22_050, 1), 0.3, np.float32)
    bad[9_000] = np.nan
    sf.write(str(nan_aiff), bad, 22_050, format="AIFF", subtype="FLOAT")
    expected = {
        silent_aiff: (422, "silent"),
        cut_aiff: (422, "truncated"),
        cut_w64: (422, "truncated"),
        nan_aiff: (422, "not-audio"),
        silent: (422, "silent"),
        text: (422, "not-audio"),
        empty: (422, "empty"),
        cut: (422, "truncated"),
        big: (413, "too-large"),
    }
    for path, (status, slug) in expected.items():
        code, body = _upload(client, path)
        assert code == status, (path.name, body)
        assert str(body["type"]).endswith(slug), body
        assert str(tmp_path) not in str(body), body  # the server's own paths are not the client's business
    data = Path(client.app.state.audio.audio_dir)  # type: ignore[attr-defined]
    assert not data.exists() or not any(data.iterdir())
    tmp = Path(client.app.state.audio.tmp_dir)  # type: ignore[attr-defined]
    assert not any(tmp.iterdir())


def test_upload_needs_the_token_and_a_multipart_body(client: TestClient) -> None:
    assert client.post("/v1/audio", files={"file": ("a.wav", b"x")}, headers=NO_AUTH).status_code == 401
    assert client.post("/v1/audio", files={"file": ("a.wav", b"x")}).status_code == 403  # a viewer
    assert client.get("/v1/audio/" + "0" * 64, headers=NO_AUTH).status_code == 401  # reads need one too
    resp = client.post("/v1/audio", content=b"raw", headers={**TOKEN, "Content-Type": "audio/wav"})
    assert resp.status_code == 400
    assert client.get("/v1/audio/" + "0" * 64).status_code == 404
    assert client.get("/v1/audio/not-a-hash").status_code == 422


def test_analysis_progress_and_result_go_out_on_mqtt(
    tmp_path: Path, redis_url: str, mqtt_url: str, unique: str
) -> None:
    from wow_proto import topics
    from wow_proto.events import Event

    from tests.support.mqtt import TestClient as MqttTestClient

    watcher = MqttTestClient(mqtt_url)
    watcher.subscribe(topics.all_events("audio"))
    settings = _settings(tmp_path, redis_url, unique, mqtt_url=mqtt_url)
    path = write_click_track(
        tmp_path / "m.wav", duration_s=6.0, stereo=False, sr=22_050, seed=int(unique, 16) % 1000
    )
    with TestClient(create_app(settings), headers=VIEWER) as client:
        deadline = time.monotonic() + 10
        while client.get("/readyz").status_code != 200 and time.monotonic() < deadline:
            time.sleep(0.05)
        _, info = _upload(client, path)
        kinds: list[str] = []
        while "audio-analyzed" not in kinds:
            msg = watcher.expect(timeout_s=60)
            ev = Event.model_validate_json(msg.payload)
            if getattr(ev.data, "audio_id", None) == info["audio_id"]:
                kinds.append(ev.kind)
                assert msg.topic == topics.event("audio", ev.kind)
    assert "audio-progress" in kinds
    watcher.close()


def test_band_envelopes_are_cached_in_redis(client: TestClient, tmp_path: Path, redis_url: str) -> None:
    import redis as redis_sync

    path = write_click_track(tmp_path / "cache.wav", duration_s=6.0, stereo=False, sr=22_050, seed=7)
    _, info = _upload(client, path)
    audio_id = str(info["audio_id"])
    _wait_ready(client, audio_id)
    settings: AudioSettings = client.app.state.audio_settings  # type: ignore[attr-defined]
    r = redis_sync.Redis.from_url(redis_url)
    assert r.exists(settings.redis_key("band", audio_id, "bass"))
    first = client.get(
        f"/v1/audio/{audio_id}/bands/custom", params={"lo": 4000, "hi": 6000, "height": 0.3}
    ).json()
    assert r.exists(settings.redis_key("band", audio_id, "custom:4000:6000"))
    # With the spectrogram gone, only the cache can answer: a repeated query must not recompute.
    client.app.state.audio.paths.spectrogram(audio_id).unlink()  # type: ignore[attr-defined]
    again = client.get(
        f"/v1/audio/{audio_id}/bands/custom", params={"lo": 4000, "hi": 6000, "height": 0.3}
    ).json()
    assert again["peaks_s"] == first["peaks_s"]
    other = client.get(
        f"/v1/audio/{audio_id}/bands/custom", params={"lo": 4000, "hi": 6000, "height": 0.6}
    ).json()
    assert len(other["peaks_s"]) <= len(first["peaks_s"])
    r.close()


def test_tracks_over_the_length_limit_are_refused(tmp_path: Path, redis_url: str, unique: str) -> None:
    settings = _settings(tmp_path, redis_url, unique, max_duration_min=0.05)
    path = write_click_track(tmp_path / "long.wav", duration_s=4.0, stereo=False, sr=22_050)
    with TestClient(create_app(settings), headers=VIEWER) as client:
        code, body = _upload(client, path)
    assert code == 422 and str(body["type"]).endswith("too-long")


def test_an_oversize_upload_is_refused_before_it_is_read(client: TestClient) -> None:
    """The findings: a declared 300 MB Content-Length was not used to refuse at once, and a huge form
    field beside the file was read whole. The client here has a 2 MB limit."""
    declared = client.post(
        "/v1/audio",
        content=b"--b\r\n",
        headers={
            **TOKEN,
            "Content-Type": "multipart/form-data; boundary=b",
            "Content-Length": str(300 * 2**20),
        },
    )
    assert declared.status_code == 413 and "declared" in declared.json()["detail"]
    field = client.post(
        "/v1/audio",
        data={"note": "x" * (200 * 1024)},
        files={"file": ("a.wav", b"RIFF")},
        headers=TOKEN,
    )
    assert field.status_code == 413 and "beside" in field.json()["detail"]


def test_the_m4a_decoder_runs_under_a_memory_cap(
    client: TestClient, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """ffmpeg decodes hostile bytes under caps (`wow_kit.confined`). The cap is real: at 16 MB of address
    space, ffmpeg cannot decode a small, sound m4a, and the upload is refused with nothing left behind."""
    from wow_kit import confined

    source = write_click_track(tmp_path / "click.wav", fmt="WAV", duration_s=4.0, stereo=False)
    song = tmp_path / "song.m4a"
    _ffmpeg("-i", str(source), "-c:a", "aac", "-b:a", "128k", str(song))
    monkeypatch.setattr(confined, "MEMORY_BYTES", 16 << 20)
    code, body = _upload(client, song)
    assert code == 422 and str(body["type"]).endswith("not-audio"), body
    tmp = Path(client.app.state.audio.tmp_dir)  # type: ignore[attr-defined]
    assert not any(tmp.iterdir())
