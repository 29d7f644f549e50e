"""Audio-analysis benchmarks, ours beside the plain librosa reference in the same run.

Goals: full analysis ≤ ¼ of the reference's warm time on a 5-minute 48 kHz stereo track; the first analysis
in a fresh process ≤ 2 s slower than a warm one; a band query with new thresholds ≤ 20 ms and a cached
band ≤ 5 ms through REST; a 30-minute track in ≤ 2 GB RSS. Results must match the reference.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import soundfile as sf
from wow_audio.analysis.pipeline import analyze, mono_from_file

from bench.audio_reference import reference_analyze
from bench.common import REPEAT, Timing, interleaved, report, report_pair
from tests.support.audio import click_track

FRESH = """
import sys, time, json
t0 = time.perf_counter()
from wow_audio.analysis.pipeline import analyze, mono_from_file
mono, sr = mono_from_file(sys.argv[1])
t1 = time.perf_counter()
analyze(mono, sr)
t2 = time.perf_counter()
# VmHWM, not ru_maxrss: Linux carries ru_maxrss over fork and exec, so a child would report its parent's peak.
hwm_kb = next(int(l.split()[1]) for l in open("/proc/self/status") if l.startswith("VmHWM:"))
print(json.dumps({"import_load_s": t1 - t0, "first_analysis_s": t2 - t1, "max_rss_mb": hwm_kb / 1024}))
"""


def song(path: Path, minutes: float, seed: int = 0) -> Path:
    """A synthetic song: the click track plus a chord pad that changes every 30 s (sections)."""
    sr = 48_000
    y = click_track(duration_s=minutes * 60, sr=sr, stereo=True, seed=seed)
    t = np.arange(len(y)) / sr
    chords = np.array([220.0, 261.6, 329.6, 196.0])
    root = chords[(t // 30).astype(int) % len(chords)]
    pad = 0.05 * (np.sin(2 * np.pi * root * t) + np.sin(2 * np.pi * 1.5 * root * t))
    y[:, 0] += pad.astype(np.float32)
    y[:, 1] += pad.astype(np.float32)
    sf.write(str(path), np.clip(y, -1, 1), sr, subtype="PCM_16")
    return path


def f_measure(ref: np.ndarray, est: np.ndarray, window_s: float = 0.07) -> float:
    if len(ref) == 0 or len(est) == 0:
        return 0.0
    hits = sum(np.any(np.abs(est - r) <= window_s) for r in ref)
    precision, recall = hits / len(est), hits / len(ref)
    return 0.0 if hits == 0 else 2 * precision * recall / (precision + recall)


def bench_pipeline(path: Path) -> dict[str, object]:
    """Warm, interleaved, five rounds each: decode plus the whole analysis on both sides."""

    def ours() -> object:
        mono, sr = mono_from_file(path)
        return analyze(mono, sr)

    t = interleaved({"ours": ours, "reference": lambda: reference_analyze(path)})
    mono, sr = mono_from_file(path)
    feats = analyze(mono, sr)
    ref = reference_analyze(path)
    close = all(
        np.allclose(getattr(feats, k), ref[k], rtol=1e-4, atol=1e-5)
        for k in (
            "rms",
            "spectral_centroid_hz",
            "spectral_rolloff_hz",
            "zero_crossing_rate",
            "onset_envelope",
        )
    )
    return report_pair(
        "audio_full_analysis_5min_48k_stereo",
        t["ours"],
        t["reference"],
        "uv run python -m bench audio",
        tempo_diff_bpm=round(abs(feats.tempo_bpm - ref["tempo_bpm"]), 4),
        beat_f_measure_vs_reference=round(f_measure(ref["beats_s"], feats.beats_s), 4),
        features_allclose=close,
        goal="ratio >= 4",
    )


SERVICE = """
import json, sys, time, tempfile
t0 = time.perf_counter()
from pathlib import Path
from fastapi.testclient import TestClient
from wow_audio.app import create_app
from wow_audio.settings import AudioSettings

AUTH = {"Authorization": "Bearer wow-dev-token"}

def analyse(client, path):
    with open(path, "rb") as fh:
        t = time.perf_counter()
        reply = client.post("/v1/audio", files={"file": (Path(path).name, fh)}, headers=AUTH)
    reply.raise_for_status()
    url = "/v1/audio/" + reply.json()["audio_id"]
    while True:
        # An error reply is an error, not "not ready yet": a poll that cannot see the job must not spin.
        status = client.get(url, headers=AUTH).raise_for_status().json()["status"]
        if status in ("ready", "failed"):
            break
        if time.perf_counter() - t > 600:
            raise SystemExit("the analysis never finished")
        time.sleep(0.01)
    if status == "failed":
        raise SystemExit("the analysis failed")
    return time.perf_counter() - t

with tempfile.TemporaryDirectory() as data:
    settings = AudioSettings(dev_mode=True, mqtt_url=None, data_dir=Path(data), redis_prefix="wowbench-fresh")
    with TestClient(create_app(settings)) as client:
        first = analyse(client, sys.argv[1])   # at once: the start-up warm-up may still be running
        total = time.perf_counter() - t0
        second = analyse(client, sys.argv[2])
print(json.dumps({"first_s": first, "warm_s": second, "process_s": total}))
"""

COLD_REFERENCE = """
import json, sys, time
t0 = time.perf_counter()
from pathlib import Path
from bench.audio_reference import reference_analyze
reference_analyze(Path(sys.argv[1]))
print(json.dumps({"process_s": time.perf_counter() - t0}))
"""


def _fresh(code: str, *args: Path) -> dict[str, float]:
    """One fresh interpreter running `code`, as a deployed process starts: with its bytecode on disk.

    PYTHONDONTWRITEBYTECODE (set on some machines, this one included) would make every fresh process compile
    all of FastAPI, librosa and scipy from source, about 15 s that no installed service pays; so it is
    dropped here, for both sides alike."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    out = subprocess.run(
        [sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True, check=True, env=env
    )
    data: dict[str, float] = json.loads(out.stdout.strip().splitlines()[-1])
    return data


def bench_fresh(path: Path, other: Path) -> list[dict[str, object]]:
    """Cold, both sides: a fresh process each time, nothing pre-warmed, five rounds interleaved.

    Ours is the service from start-up to the first track's analysis ready (it is uploaded at once, not
    after the service's own warm-up); the reference is a process that imports librosa and analyses the
    track. Also: in the same fresh service, the first analysis against a second, warm one (goal ≤ +2 s)."""
    ours: list[dict[str, float]] = []
    ref: list[float] = []
    # One discarded round a side writes the bytecode an install would have written (see `_fresh`).
    _fresh(SERVICE, path, other)
    _fresh(COLD_REFERENCE, path)
    for _ in range(REPEAT):
        ours.append(_fresh(SERVICE, path, other))
        ref.append(_fresh(COLD_REFERENCE, path)["process_s"])
    cold = report_pair(
        "audio_cold_process_to_first_analysis",
        Timing(tuple(o["process_s"] for o in ours)),
        Timing(tuple(ref)),
        "uv run python -m bench audio",
    )
    extra = [o["first_s"] - o["warm_s"] for o in ours]
    first = report(
        "audio_first_analysis_fresh_service",
        statistics.median(o["first_s"] for o in ours),
        None,
        warm_s=round(statistics.median(o["warm_s"] for o in ours), 3),
        extra_s=f"{statistics.median(extra):.3f} ({min(extra):.3f}–{max(extra):.3f})",
        goal="extra <= 2 s",
    )
    return [cold, first]


def bench_rss(tmp: Path) -> dict[str, object]:
    long_track = song(tmp / "long.wav", 30.0)
    out = subprocess.run(
        [sys.executable, "-c", FRESH, str(long_track)], capture_output=True, text=True, check=True
    )
    data = json.loads(out.stdout.strip().splitlines()[-1])
    return report(
        "audio_30min_peak_rss",
        data["first_analysis_s"],
        None,
        max_rss_mb=round(data["max_rss_mb"]),
        goal="<= 2048 MB",
    )


def bench_bands(path: Path) -> list[dict[str, object]]:
    from fastapi.testclient import TestClient
    from wow_audio.app import create_app
    from wow_audio.settings import AudioSettings

    with tempfile.TemporaryDirectory() as data:
        settings = AudioSettings(
            dev_mode=True, mqtt_url=None, data_dir=Path(data), redis_prefix="wowbench", warm_up=False
        )
        with TestClient(create_app(settings)) as client, path.open("rb") as fh:
            info = client.post(
                "/v1/audio",
                files={"file": ("song.wav", fh)},
                headers={"Authorization": "Bearer wow-dev-token"},
            ).json()
            audio_id = info["audio_id"]
            auth = {"Authorization": "Bearer wow-dev-token"}
            while client.get(f"/v1/audio/{audio_id}", headers=auth).raise_for_status().json()[
                "status"
            ] not in ("ready", "failed"):
                time.sleep(0.05)
            url = f"/v1/audio/{audio_id}/bands/bass"
            fresh = []
            for i in range(20):
                t0 = time.perf_counter()
                client.get(
                    url,
                    params={"height": 0.2 + i * 0.01, "distance": 0.2, "prominence": 0.05},
                    headers=auth,
                ).raise_for_status()
                fresh.append(time.perf_counter() - t0)
            cached = []
            for _ in range(20):
                t0 = time.perf_counter()
                client.get(url, params={"height": 0.3}, headers=auth).raise_for_status()
                cached.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            client.get(
                f"/v1/audio/{audio_id}/bands/custom", params={"lo": 100, "hi": 300}, headers=auth
            ).raise_for_status()
            custom_first = time.perf_counter() - t0
    return [
        report(
            "band_query_new_thresholds",
            float(np.median(fresh)),
            None,
            p95_s=round(float(np.percentile(fresh, 95)), 4),
            goal="<= 0.020 s",
        ),
        report("band_query_cached", float(np.median(cached)), None, goal="<= 0.005 s"),
        report("band_query_new_custom_band", custom_first, None),
    ]


def run() -> list[dict[str, object]]:
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        track = song(tmp / "song.wav", 5.0)
        rows = [bench_pipeline(track)]
        rows += bench_fresh(track, song(tmp / "other.wav", 5.0, seed=1))
        rows += bench_bands(track)
        rows.append(bench_rss(tmp))
    return rows


if __name__ == "__main__":
    run()
