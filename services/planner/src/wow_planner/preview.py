"""The Studio's preview of a rendered show: one window sampled on a regular grid, as lists or packed arrays.

Pure: the render comes in, numpy arrays go out. Both REST forms (``PreviewResponse`` and ``PreviewPacked``)
come from the same ``Window``, so they can never disagree. After an edit most of a show is unchanged, so a
packed preview can be a patch: only the runs of samples that differ from a preview the client already holds.
"""

from __future__ import annotations

import threading
import uuid
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from wow_proto.ids import vessel_ids
from wow_proto.lights import lit_rgb
from wow_proto.planner import PreviewPacked, PreviewRequest, PreviewResponse, SampleRun, VesselPreview
from wow_proto.show import PackedArray

from wow_planner.compile.compiler import JET_HZ, LIGHT_HZ, Rendered


class EmptyWindowError(ValueError):
    """The requested window ends before it starts."""


@dataclass(frozen=True)
class Window:
    t_s: np.ndarray
    """Sample times [s; show time], shape (T,)."""
    ids: list[str]
    pos_m: np.ndarray
    """(T, V, 2) east, north [m; local ENU]."""
    heading_rad: np.ndarray
    """(T, V) [rad; ENU]."""
    rgb: np.ndarray
    """(T, V, 3, 3) uint8: zone × r, g, b with intensity applied [0–255]."""
    jet_m: np.ndarray
    """(T, V) jet height, 0 when the valve is shut [m]."""


def sample_window(req: PreviewRequest, r: Rendered) -> Window:
    """Sample the render on ``[t0_s, t1_s]`` at ``rate_hz`` for the requested vessels."""
    end = req.project.duration_s if req.t1_s is None else min(req.t1_s, req.project.duration_s)
    if end < req.t0_s:
        raise EmptyWindowError(f"t1_s {end} is before t0_s {req.t0_s}")
    n = req.project.fleet.vessel_count
    chosen = [i for i in (req.vessels if req.vessels is not None else range(n)) if 0 <= i < n]
    t = req.t0_s + np.arange(int(np.floor((end - req.t0_s) * req.rate_hz + 1e-6)) + 1) / req.rate_hz
    pos = r.plan.positions_at(t)[:, chosen]
    head = np.stack([np.interp(t, r.plan.t_s, r.plan.heading_rad[i]) for i in chosen], axis=1)
    li = np.clip(np.round(t * LIGHT_HZ).astype(int), 0, len(r.lights) - 1)
    ji = np.clip(np.round(t * JET_HZ).astype(int), 0, len(r.heights_m) - 1)
    heights, valve = r.seen_jets()
    lit = r.lights[li] if len(chosen) == n else r.lights[li][:, chosen]
    rgb = lit_rgb(lit)
    jet = np.where(valve[ji][:, chosen], heights[ji][:, chosen], 0.0)
    all_ids = vessel_ids(n)
    return Window(t, [all_ids[i] for i in chosen], pos, head.reshape(len(t), len(chosen)), rgb, jet)


def as_lists(w: Window, r: Rendered, elapsed_s: float) -> PreviewResponse:
    return PreviewResponse(
        t_s=np.round(w.t_s, 4).tolist(),
        vessels=[
            VesselPreview(
                vessel_id=vid,
                x_m=np.round(w.pos_m[:, j, 0], 4).tolist(),
                y_m=np.round(w.pos_m[:, j, 1], 4).tolist(),
                heading_rad=np.round(w.heading_rad[:, j], 4).tolist(),
                rgb=w.rgb[:, j].astype(int).tolist(),
                jet_m=np.round(w.jet_m[:, j], 3).tolist(),
            )
            for j, vid in enumerate(w.ids)
        ],
        report=r.report,
        warnings=r.warnings,
        elapsed_s=elapsed_s,
    )


@dataclass(frozen=True)
class Packed:
    """A window as the Studio receives it, kept so the next preview can be sent as a patch against it."""

    t0_s: float
    """[s; show time]"""
    rate_hz: float
    ids: tuple[str, ...]
    motion: npt.NDArray[np.float32]
    """(T, V, 4) <f4: east, north [m; local ENU], heading [rad; ENU], jet [m]."""
    rgb: npt.NDArray[np.uint8]
    """(T, V, 9) <u1."""

    @property
    def nbytes(self) -> int:
        return int(self.motion.nbytes + self.rgb.nbytes)

    def same_window(self, other: Packed) -> bool:
        return (
            self.t0_s == other.t0_s
            and self.rate_hz == other.rate_hz
            and self.ids == other.ids
            and self.motion.shape == other.motion.shape
        )


RUN_GAP = 16
"""Changed runs with at most this many unchanged samples between them travel as one: a run costs more to
describe than a few rows."""


def pack(w: Window, req: PreviewRequest) -> Packed:
    n_t, n_v = len(w.t_s), len(w.ids)
    motion = np.empty((n_t, n_v, 4), dtype="<f4")
    motion[..., 0:2] = w.pos_m
    motion[..., 2] = w.heading_rad
    motion[..., 3] = w.jet_m
    rgb = np.ascontiguousarray(w.rgb.reshape(n_t, n_v, 9), dtype="<u1")
    return Packed(req.t0_s, req.rate_hz, tuple(w.ids), motion, rgb)


def changed_runs(old: Packed, new: Packed, gap: int = RUN_GAP) -> list[SampleRun]:
    """The runs of samples where ``new`` differs from ``old`` (same window), nearby runs merged."""
    differs = (old.motion != new.motion).any(axis=(1, 2)) | (old.rgb != new.rgb).any(axis=(1, 2))
    rows = np.flatnonzero(differs)
    if len(rows) == 0:
        return []
    breaks = np.flatnonzero(np.diff(rows) > gap + 1)
    firsts = np.r_[rows[0], rows[breaks + 1]]
    lasts = np.r_[rows[breaks], rows[-1]]
    return [SampleRun(first=int(a), count=int(b - a + 1)) for a, b in zip(firsts, lasts, strict=True)]


def as_packed(
    p: Packed, r: Rendered, elapsed_s: float, preview_id: str, base: tuple[str, Packed] | None = None
) -> PreviewPacked:
    """The full preview, or with ``base`` (its id and arrays, same window) a patch against it."""
    n_t = p.motion.shape[0]
    if base is not None and base[1].same_window(p):
        runs = changed_runs(base[1], p)
        rows = np.concatenate([np.arange(u.first, u.first + u.count) for u in runs]) if runs else np.arange(0)
        motion, rgb, base_id = p.motion[rows], p.rgb[rows], base[0]
    else:
        runs = [SampleRun(first=0, count=n_t)] if n_t else []
        motion, rgb, base_id = p.motion, p.rgb, None
    return PreviewPacked(
        preview_id=preview_id,
        base_preview_id=base_id,
        t0_s=p.t0_s,
        rate_hz=p.rate_hz,
        n_samples=n_t,
        vessel_ids=list(p.ids),
        runs=runs,
        motion=PackedArray(dtype="<f4", shape=list(motion.shape), data=motion.tobytes()),
        rgb=PackedArray(dtype="<u1", shape=list(rgb.shape), data=rgb.tobytes()),
        report=r.report,
        warnings=r.warnings,
        elapsed_s=elapsed_s,
    )


class PreviewCache:
    """The packed previews recently sent, by id, bounded in bytes: the bases later patches are cut against.

    A client whose base has gone (evicted, or another planner process served it) simply gets a full preview.
    """

    def __init__(self, max_bytes: int = 96 * 2**20) -> None:
        self.max_bytes = max_bytes
        self._items: OrderedDict[str, Packed] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()  # previews are packed on worker threads

    def get(self, preview_id: str | None) -> tuple[str, Packed] | None:
        with self._lock:
            hit = self._items.get(preview_id) if preview_id is not None else None
            if preview_id is None or hit is None:
                return None
            self._items.move_to_end(preview_id)
            return preview_id, hit

    def put(self, p: Packed) -> str:
        preview_id = uuid.uuid4().hex
        with self._lock:
            self._items[preview_id] = p
            self._bytes += p.nbytes
            while self._bytes > self.max_bytes and len(self._items) > 1:
                _, old = self._items.popitem(last=False)
                self._bytes -= old.nbytes
        return preview_id

    def __len__(self) -> int:
        return len(self._items)
