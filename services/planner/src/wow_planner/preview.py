"""The Studio's preview of a rendered show: one window sampled on a regular grid, as lists or packed arrays.

Pure: the render comes in, numpy arrays go out. Both REST forms (``PreviewResponse`` and ``PreviewPacked``)
come from the same ``Window``, so they can never disagree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from wow_proto.ids import vessel_ids
from wow_proto.planner import PreviewPacked, PreviewRequest, PreviewResponse, VesselPreview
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
    lit = r.lights[li][:, chosen].astype(np.float64)
    rgb = np.round(lit[..., :3] * lit[..., 3:4] / 255.0).astype(np.uint8)
    jet = np.where(r.valve[ji][:, chosen], r.heights_m[ji][:, chosen], 0.0)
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


def as_packed(w: Window, req: PreviewRequest, r: Rendered, elapsed_s: float) -> PreviewPacked:
    n_t, n_v = len(w.t_s), len(w.ids)
    motion = np.empty((n_t, n_v, 4), dtype="<f4")
    motion[..., 0:2] = w.pos_m
    motion[..., 2] = w.heading_rad
    motion[..., 3] = w.jet_m
    return PreviewPacked(
        t0_s=req.t0_s,
        rate_hz=req.rate_hz,
        n_samples=n_t,
        vessel_ids=w.ids,
        motion=PackedArray(dtype="<f4", shape=[n_t, n_v, 4], data=motion.tobytes()),
        rgb=PackedArray(dtype="<u1", shape=[n_t, n_v, 9], data=w.rgb.reshape(n_t, n_v, 9).tobytes()),
        report=r.report,
        warnings=r.warnings,
        elapsed_s=elapsed_s,
    )
