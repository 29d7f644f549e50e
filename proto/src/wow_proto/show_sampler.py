"""One sampling API for planner, Studio preview and vessel: ``Show.state_at(vessel_id, t)``.

Motion is interpolated with cubic Hermite splines through pose and velocity feedforward, so the sampled path
is C¹ and agrees with the feedforward the controller uses. Lights and the jet valve hold their last sample
(a strobe must stay crisp); jet height is interpolated linearly. Times outside the show clamp to its ends:
before the start a vessel holds its first pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from wow_proto.show import PackedArray, ShowFile, ShowHeader, VesselTrack
from wow_proto.show_codec import decode_show, unpack

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class VesselSample:
    """The expected state of one vessel at one show time."""

    t_s: float
    """[s; show time]"""
    x_m: float
    """[m; local ENU]"""
    y_m: float
    """[m; local ENU]"""
    heading_rad: float
    """[rad; ENU, CCW from east]"""
    vx_mps: float
    """[m/s; local ENU]"""
    vy_mps: float
    """[m/s; local ENU]"""
    yaw_rate_radps: float
    """[rad/s]"""
    lights_rgbi: npt.NDArray[np.uint8]
    """[3 zones × (r, g, b, intensity·255)]"""
    jet_height_m: float
    """[m]"""
    jet_on: bool


@dataclass(frozen=True, slots=True)
class _Track:
    x: F64
    y: F64
    psi: F64
    vx: F64
    vy: F64
    r: F64
    lights: npt.NDArray[np.uint8]
    jet_h: F64
    jet_on: npt.NDArray[np.uint8]


def _blend(p0: F64, p1: F64, m0: F64, m1: F64, frac: F64) -> F64:
    """The cubic Hermite basis at fractions frac ∈ [0, 1] between two samples."""
    f2, f3 = frac * frac, frac * frac * frac
    out = (2 * f3 - 3 * f2 + 1) * p0 + (f3 - 2 * f2 + frac) * m0 + (-2 * f3 + 3 * f2) * p1 + (f3 - f2) * m1
    return np.asarray(out, dtype=np.float64)


def _blend_rate(p0: F64, p1: F64, m0: F64, m1: F64, frac: F64, dt: float) -> F64:
    """The derivative of _blend in time [per s]: what the curve's velocity is between samples."""
    f2 = frac * frac
    out = (6 * f2 - 6 * frac) * (p0 - p1) + (3 * f2 - 4 * frac + 1) * m0 + (3 * f2 - 2 * frac) * m1
    return np.asarray(out / dt, dtype=np.float64)


def _hermite(p: F64, v: F64, idx: npt.NDArray[np.intp], frac: F64, dt: float) -> F64:
    """Cubic Hermite between samples idx and idx+1 at fractions frac ∈ [0, 1]."""
    return _blend(p[idx], p[idx + 1], v[idx] * dt, v[idx + 1] * dt, frac)


def _hermite_rows(
    p: F64, v: F64, rows: npt.NDArray[np.intp], idx: npt.NDArray[np.intp], frac: F64, dt: float
) -> F64:
    """_hermite on stacked tracks: row rows[k], between samples idx[k] and idx[k]+1."""
    return _blend(p[rows, idx], p[rows, idx + 1], v[rows, idx] * dt, v[rows, idx + 1] * dt, frac)


class Show:
    """A decoded show with numpy-backed tracks, sampled by show time."""

    def __init__(self, show: ShowFile) -> None:
        self.file = show
        self.header: ShowHeader = show.header
        self._tracks = {t.vessel_id: _to_track(t) for t in show.vessels}
        self._row = {v: i for i, v in enumerate(show.header.vessel_ids)}
        self._stack: F64 | None = None

    @classmethod
    def from_bytes(cls, raw: bytes, *, verify: bool = True) -> Show:
        return cls(decode_show(raw, verify=verify))

    @property
    def vessel_ids(self) -> list[str]:
        return list(self.header.vessel_ids)

    def motion_at(self, vessel_id: str, times_s: npt.ArrayLike) -> dict[str, F64]:
        """Vectorised motion sample: x_m, y_m, heading_rad, vx_mps, vy_mps, yaw_rate_radps.

        Velocity is the position curve's own derivative (the curve the vessel flies); yaw rate is
        interpolated linearly."""
        tr = self._tracks[vessel_id]
        dt = 1.0 / self.header.motion_rate_hz
        idx, frac = self._locate(np.asarray(times_s, dtype=np.float64), dt, len(tr.x))
        vx = _blend_rate(tr.x[idx], tr.x[idx + 1], tr.vx[idx] * dt, tr.vx[idx + 1] * dt, frac, dt)
        vy = _blend_rate(tr.y[idx], tr.y[idx + 1], tr.vy[idx] * dt, tr.vy[idx + 1] * dt, frac, dt)
        return {
            "x_m": _hermite(tr.x, tr.vx, idx, frac, dt),
            "y_m": _hermite(tr.y, tr.vy, idx, frac, dt),
            "heading_rad": _hermite(tr.psi, tr.r, idx, frac, dt),
            "vx_mps": vx,
            "vy_mps": vy,
            "yaw_rate_radps": tr.r[idx] * (1 - frac) + tr.r[idx + 1] * frac,
        }

    def poses_many(self, vessel_ids: list[str], times_s: npt.ArrayLike) -> tuple[F64, F64, F64]:
        """Expected (x_m, y_m, heading_rad) of vessel_ids[k] at times_s[k], all at once [m; local ENU].

        For a fleet monitor that checks thousands of samples a second: one numpy pass instead of one
        ``motion_at`` call per sample. Every track has the same sample count, so the tracks stack."""
        stack = self._stacked()
        rows = np.fromiter((self._row[v] for v in vessel_ids), dtype=np.intp, count=len(vessel_ids))
        dt = 1.0 / self.header.motion_rate_hz
        idx, frac = self._locate(np.asarray(times_s, dtype=np.float64), dt, stack.shape[2])
        return (
            _hermite_rows(stack[0], stack[1], rows, idx, frac, dt),
            _hermite_rows(stack[2], stack[3], rows, idx, frac, dt),
            _hermite_rows(stack[4], stack[5], rows, idx, frac, dt),
        )

    def stacked_motion(self) -> F64:
        """(6, vessels, samples): x_m, vx_mps, y_m, vy_mps, heading_rad, yaw_rate_radps, in header order."""
        return self._stacked()

    def _stacked(self) -> F64:
        """(6, vessels, samples): x, vx, y, vy, ψ, r — built on first use."""
        if self._stack is None:
            tracks = [self._tracks[v] for v in self.header.vessel_ids]
            self._stack = np.stack(
                [np.stack([getattr(t, a) for t in tracks]) for a in ("x", "vx", "y", "vy", "psi", "r")]
            )
        return self._stack

    def state_at(self, vessel_id: str, t_s: float) -> VesselSample:
        """Expected state of a vessel at show time t_s (clamped to the show)."""
        m = self.motion_at(vessel_id, [t_s])
        lights, jet_on, jet_h = self.payload_at(vessel_id, t_s)
        return VesselSample(
            t_s=float(np.clip(t_s, 0.0, self.header.duration_s)),
            x_m=float(m["x_m"][0]),
            y_m=float(m["y_m"][0]),
            heading_rad=float(m["heading_rad"][0]),
            vx_mps=float(m["vx_mps"][0]),
            vy_mps=float(m["vy_mps"][0]),
            yaw_rate_radps=float(m["yaw_rate_radps"][0]),
            lights_rgbi=lights,
            jet_height_m=jet_h,
            jet_on=jet_on,
        )

    def payload_at(self, vessel_id: str, t_s: float) -> tuple[npt.NDArray[np.uint8], bool, float]:
        """Lights [3 zones × rgbi], jet valve and jet height [m] at show time t_s, without the motion."""
        tr = self._tracks[vessel_id]
        li = self._hold_index(t_s, self.header.light_rate_hz, len(tr.lights))
        jdt = 1.0 / self.header.jet_rate_hz
        jidx, jfrac = self._locate(np.asarray([t_s]), jdt, len(tr.jet_h))
        jet_h = float(tr.jet_h[jidx[0]] * (1 - jfrac[0]) + tr.jet_h[jidx[0] + 1] * jfrac[0])
        ji = self._hold_index(t_s, self.header.jet_rate_hz, len(tr.jet_on))
        return tr.lights[li].copy(), bool(tr.jet_on[ji]), jet_h

    def motion_samples(self, vessel_id: str) -> dict[str, F64]:
        """The stored motion samples at motion_rate_hz from t = 0: x_m, y_m [m; local ENU], vx_mps, vy_mps
        [m/s], heading_rad [rad; ENU], yaw_rate_radps [rad/s]; the knots and tangents of the flown curve."""
        tr = self._tracks[vessel_id]
        return {"x_m": tr.x, "y_m": tr.y, "vx_mps": tr.vx, "vy_mps": tr.vy, "heading_rad": tr.psi,
                "yaw_rate_radps": tr.r}  # fmt: skip

    def light_samples(self, vessel_id: str) -> npt.NDArray[np.uint8]:
        """Every light sample at light_rate_hz from t = 0, each held until the next: (n, zones, r g b i)."""
        return self._tracks[vessel_id].lights

    def jet_samples(self, vessel_id: str) -> tuple[F64, npt.NDArray[np.uint8]]:
        """Jet height [m] (linear between samples) and valve (held) at jet_rate_hz from t = 0."""
        tr = self._tracks[vessel_id]
        return tr.jet_h, tr.jet_on

    def _locate(self, t: F64, dt: float, n: int) -> tuple[npt.NDArray[np.intp], F64]:
        pos = np.clip(t, 0.0, self.header.duration_s) / dt
        idx = np.clip(np.floor(pos).astype(np.intp), 0, max(n - 2, 0))
        frac = np.clip(pos - idx, 0.0, 1.0)
        return idx, frac

    def _hold_index(self, t_s: float, rate_hz: float, n: int) -> int:
        # The small epsilon keeps a time that lands exactly on a sample from falling to the previous one.
        k = int(np.floor(np.clip(t_s, 0.0, self.header.duration_s) * rate_hz + 1e-9))
        return min(max(k, 0), n - 1)


def _f64(arr: PackedArray) -> F64:
    return unpack(arr).astype(np.float64)


def _to_track(track: VesselTrack) -> _Track:
    f = _f64
    return _Track(
        x=f(track.x_m),
        y=f(track.y_m),
        psi=f(track.heading_rad),
        vx=f(track.vx_mps),
        vy=f(track.vy_mps),
        r=f(track.yaw_rate_radps),
        lights=np.asarray(unpack(track.lights_rgbi), dtype=np.uint8),
        jet_h=f(track.jet_height_m),
        jet_on=np.asarray(unpack(track.jet_on), dtype=np.uint8),
    )
