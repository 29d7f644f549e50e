"""The show player: one vessel's part of a verified show, sampled on the show clock."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicHermiteSpline
from wow_proto.show_codec import ShowIntegrityError, decode_show
from wow_proto.show_sampler import Show
from wow_proto.timebase import ShowSeconds

F64 = npt.NDArray[np.float64]
U8 = npt.NDArray[np.uint8]


class ShowRejectedError(ValueError):
    """The show bytes are not a show this vessel may fly."""


class ShowPlayer:
    def __init__(self, show: Show, vessel_id: str) -> None:
        """From a show already decoded and verified (see ``from_bytes``)."""
        if vessel_id not in show.header.vessel_ids:
            raise ShowRejectedError(f"vessel {vessel_id} has no part in this show")
        self.show = show
        self.vessel_id = vessel_id
        self.content_hash = show.header.content_hash
        self.duration_s = ShowSeconds(show.header.duration_s)
        self.area_xy = show.header.area.as_xy()
        # One vector-valued cubic Hermite through pose and velocity, the same curve as Show.motion_at,
        # evaluated in one call per horizon (the controller asks for it ten times a second).
        m = show.motion_at(
            vessel_id, np.arange(show.header.samples(show.header.motion_rate_hz)) / show.header.motion_rate_hz
        )
        knots = np.arange(len(m["x_m"])) / show.header.motion_rate_hz
        values = np.stack([m["x_m"], m["y_m"], m["heading_rad"]], axis=1)
        slopes = np.stack([m["vx_mps"], m["vy_mps"], m["yaw_rate_radps"]], axis=1)
        self._spline = CubicHermiteSpline(knots, values, slopes)

    @classmethod
    def from_bytes(cls, raw: bytes, vessel_id: str, expected_hash: str | None = None) -> ShowPlayer:
        """Decode a show file and verify its content hash (and that it is the one expected)."""
        try:
            file = decode_show(raw, verify=True)
        except (ShowIntegrityError, ValueError) as exc:
            raise ShowRejectedError(
                f"show does not decode or its content hash does not verify: {exc}"
            ) from exc
        got = file.header.content_hash
        if expected_hash is not None and got != expected_hash:
            raise ShowRejectedError(f"show hash {got[:12]}… is not the expected {expected_hash[:12]}…")
        return cls(Show(file), vessel_id)

    def pose(self, t_show_s: F64) -> tuple[F64, F64, F64]:
        """x [m; ENU], y [m; ENU], heading [rad] at show times (clamped to the show: first and last pose)."""
        p = self._spline(np.clip(t_show_s, 0.0, float(self.duration_s)))
        return p[:, 0], p[:, 1], p[:, 2]

    def payload(self, t_show_s: float) -> tuple[U8, bool, float]:
        """Lights [3 × rgbi], jet valve and jet height [m] at a show time."""
        return self.show.payload_at(self.vessel_id, t_show_s)
