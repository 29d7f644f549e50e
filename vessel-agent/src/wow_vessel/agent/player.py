"""The show player: one vessel's part of a verified show, sampled on the show clock."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from wow_proto.show_codec import ShowIntegrityError, decode_show
from wow_proto.show_sampler import Show
from wow_proto.timebase import ShowSeconds

F64 = npt.NDArray[np.float64]
U8 = npt.NDArray[np.uint8]


class ShowRejected(ValueError):
    """The show bytes are not a show this vessel may fly."""


class ShowPlayer:
    def __init__(self, raw: bytes, vessel_id: str, expected_hash: str | None = None) -> None:
        try:
            file = decode_show(raw, verify=True)
        except (ShowIntegrityError, ValueError) as exc:
            raise ShowRejected(f"show does not decode or its content hash does not verify: {exc}") from exc
        if expected_hash is not None and file.header.content_hash != expected_hash:
            raise ShowRejected(f"show hash {file.header.content_hash[:12]}… is not the expected {expected_hash[:12]}…")
        if vessel_id not in file.header.vessel_ids:
            raise ShowRejected(f"vessel {vessel_id} has no part in this show")
        self.show = Show(file)
        self.vessel_id = vessel_id
        self.content_hash = file.header.content_hash
        self.duration_s = ShowSeconds(file.header.duration_s)
        self.area_xy = file.header.area.as_xy()

    def pose(self, t_show_s: F64) -> tuple[F64, F64, F64]:
        """x [m; ENU], y [m; ENU], heading [rad] at show times (clamped to the show: first and last pose)."""
        m = self.show.motion_at(self.vessel_id, t_show_s)
        return m["x_m"], m["y_m"], m["heading_rad"]

    def payload(self, t_show_s: float) -> tuple[U8, bool, float]:
        """Lights [3 × rgbi], jet valve and jet height [m] at a show time."""
        s = self.show.state_at(self.vessel_id, t_show_s)
        return s.lights_rgbi, s.jet_on, s.jet_height_m
