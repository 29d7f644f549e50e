"""wow_proto.flight: the figures of the flown curve are exact or bounds, never below what the curve does."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from wow_proto.flight import Curves, figures, verdict
from wow_proto.show_sampler import Show
from wow_proto.vessel import REFERENCE_VESSEL

from tests.support.shows import line_show

F64 = npt.NDArray[np.float64]
DT = 0.1
SUB = 400


def _dense(c: Curves) -> dict[str, F64]:
    """The curve at SUB points per interval, by the Hermite basis written out here."""
    f = np.linspace(0.0, 1.0, SUB + 1)[None, None, :, None]
    p0, p1 = c.pos_m[:, :-1, None], c.pos_m[:, 1:, None]
    m0, m1 = c.vel_mps[:, :-1, None] * DT, c.vel_mps[:, 1:, None] * DT
    h = (
        (2 * f**3 - 3 * f**2 + 1) * p0
        + (f**3 - 2 * f**2 + f) * m0
        + (-2 * f**3 + 3 * f**2) * p1
        + (f**3 - f**2) * m1
    )
    d1 = ((6 * f**2 - 6 * f) * (p0 - p1) + (3 * f**2 - 4 * f + 1) * m0 + (3 * f**2 - 2 * f) * m1) / DT
    d2 = ((12 * f - 6) * (p0 - p1) + (6 * f - 4) * m0 + (6 * f - 2) * m1) / DT**2
    return {"pos": h, "vel": d1, "acc": d2}


positions = arrays(np.float64, (3, 6, 2), elements=st.floats(-3.0, 3.0))
tangents = arrays(np.float64, (3, 6, 2), elements=st.floats(-2.0, 2.0))


@settings(max_examples=300, deadline=None)
@given(positions, tangents)
def test_speed_and_acceleration_are_the_curve_s_maxima(pos: F64, vel: F64) -> None:
    c = Curves(DT, pos, vel, np.zeros(pos.shape[:2]), np.zeros(pos.shape[:2]))
    d = _dense(c)
    speed = np.hypot(d["vel"][..., 0], d["vel"][..., 1]).max(axis=2)
    accel = np.hypot(d["acc"][..., 0], d["acc"][..., 1]).max(axis=2)
    assert np.all(c.speed_max_mps() >= speed - 1e-9)
    assert np.allclose(c.speed_max_mps(), speed, rtol=1e-4, atol=1e-4)  # exact, up to the dense grid
    assert np.allclose(c.accel_max_mps2(), accel, rtol=1e-9, atol=1e-9)


@settings(max_examples=300, deadline=None)
@given(positions, tangents, arrays(np.float64, (3,), elements=st.floats(-3.0, 3.0)))
def test_thrust_and_separation_are_never_less_strict_than_the_curve(pos: F64, vel: F64, head: F64) -> None:
    pos = pos * 0.2 + np.array([0.0, 1.0, 2.0])[:, None, None]  # three hulls about 1 m apart, slow
    vel = vel * 0.3
    psi = np.repeat(head[:, None], pos.shape[1], axis=1)  # each hull holds its heading
    c = Curves(DT, pos, vel, psi, np.zeros_like(psi))
    d = _dense(c)
    hull = REFERENCE_VESSEL
    speed = np.hypot(d["vel"][..., 0], d["vel"][..., 1])[..., None]
    force = (
        hull.effective_mass_kg * d["acc"]
        + (hull.linear_damping_nspm + hull.quadratic_damping_ns2pm2 * speed) * d["vel"]
    )
    body = np.arctan2(force[..., 1], force[..., 0]) - psi[:, :-1, None]
    ratio = (np.hypot(force[..., 0], force[..., 1]) / hull.force_capacity_n(body)).max(axis=2)
    bound = c.thrust_ratio(hull)
    assert np.all(bound >= ratio - 1e-9)
    if ratio.max() <= 2.0:  # and tight where it matters: near the limit, not on a wildly infeasible curve
        assert bound.max() <= ratio.max() * 1.03
    i, j, k, low = c.close_pairs(10.0)
    gap = np.hypot(*(d["pos"][i, k] - d["pos"][j, k]).transpose(2, 0, 1)).min(axis=1)
    assert np.all(low <= gap + 1e-9)


def test_a_jump_is_a_speed_too_and_an_invalid_show_says_why() -> None:
    show = Show.from_bytes(line_show(2, duration_s=10.0, speed_mps=0.3))
    assert verdict(show).ok
    curves = Curves.of(show)
    pos = curves.pos_m.copy()
    pos[0, 50:, 0] += 50.0  # a 50 m teleport at 5 s
    jumped = Curves(curves.dt_s, pos, curves.vel_mps, curves.heading_rad, curves.yaw_rate_radps)
    f = figures(jumped, show.vessel_ids, REFERENCE_VESSEL)
    assert f.max_speed_mps > 400.0  # 50 m in 0.1 s, not "0.00 m/s"
    assert f.per_vessel[0].max_speed_mps == f.max_speed_mps and f.per_vessel[1].max_speed_mps < 0.31


def test_the_hull_holds_its_speed_limit_only_along_its_axes() -> None:
    assert abs(REFERENCE_VESSEL.speed_every_heading_mps() - 0.737) < 1e-3
