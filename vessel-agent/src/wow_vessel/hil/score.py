"""A HIL run scored against the show: the hull's ground truth against where the show put it."""

from __future__ import annotations

import math

import numpy as np
from wow_proto.hil import HilScore
from wow_proto.show_sampler import Show


def score(
    truth: list[tuple[float, float, float, float]],
    show: Show,
    slot: str,
    start_gps_s: float,
    duration_s: float,
    scenario: str,
) -> HilScore:
    """truth: (GPS time [s], x [m; ENU], y [m; ENU], heading [rad]); scored over show time [0, duration]."""
    rows = np.array(truth, dtype=np.float64).reshape(-1, 4)
    t_show = rows[:, 0] - start_gps_s
    keep = (t_show >= -1e-6) & (t_show <= duration_s + 1e-6)
    rows, t_show = rows[keep], t_show[keep]
    if len(rows) == 0:
        raise ValueError("no ground truth inside the show: did it start?")
    ref = show.motion_at(slot, t_show)
    pe = np.hypot(rows[:, 1] - ref["x_m"], rows[:, 2] - ref["y_m"])
    he = np.remainder(rows[:, 3] - ref["heading_rad"] + math.pi, 2 * math.pi) - math.pi
    return HilScore(
        scenario=scenario,
        show_s=float(t_show[-1]),
        samples=len(rows),
        pos_rmse_m=float(np.sqrt(np.mean(pe**2))),
        heading_rmse_deg=math.degrees(float(np.sqrt(np.mean(he**2)))),
        max_pos_err_m=float(pe.max()),
        ubx_frames=0,
        rtcm_frames=0,
        pwm_reads=0,
    )
