"""SCP: the output always satisfies its own certificate, and the certificate is honest."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wow_planner.motion.certificate import certify, segment_closest
from wow_planner.motion.scp.config import ScpConfig
from wow_planner.motion.scp.solve import ScpError, plan_transition
from wow_planner.motion.swap import antipodal_swap
from wow_planner.motion.trajectory import Trajectory


def _brute_min_separation(traj: Trajectory, upsample: int = 4) -> float:
    t = np.linspace(traj.t_s[0], traj.t_s[-1], (len(traj.t_s) - 1) * upsample + 1)
    pos = np.stack(
        [
            np.stack([np.interp(t, traj.t_s, traj.pos_m[v, :, c]) for c in (0, 1)], -1)
            for v in range(traj.n_vessels)
        ]
    )
    d = pos[:, None] - pos[None, :]
    dist = np.hypot(d[..., 0], d[..., 1])
    dist[np.arange(len(pos)), np.arange(len(pos))] = np.inf
    return float(dist.min())


@settings(max_examples=8, deadline=None)
@given(
    n=st.integers(min_value=2, max_value=14),
    seed=st.integers(min_value=0, max_value=1000),
    room=st.sampled_from([2.0, 3.0]),
)
def test_scp_output_satisfies_its_certificate(n: int, seed: int, room: float) -> None:
    """Whatever the instance, the certificate never claims more than the delivered trajectory has."""
    rng = np.random.default_rng(seed)
    sc = antipodal_swap(n, spacing=room)
    start, end = sc.start_m, -sc.start_m[rng.permutation(n)]
    res = plan_transition(start, end, sc.duration_s, ScpConfig(steps=30))
    cert = res.certificate
    assert _brute_min_separation(res.trajectory) >= cert.min_separation_m - 1e-6
    vel = res.trajectory.step_velocity_mps()
    assert np.hypot(vel[..., 0], vel[..., 1]).max() <= cert.max_speed_mps + 1e-9
    acc = res.trajectory.step_accel_mps2()
    assert np.hypot(acc[..., 0], acc[..., 1]).max() <= cert.max_accel_mps2 * 1.02 + 1e-9
    assert np.allclose(res.trajectory.pos_m[:, 0], start) and np.allclose(res.trajectory.pos_m[:, -1], end)


@settings(max_examples=6, deadline=None)
@given(n=st.integers(min_value=2, max_value=14), seed=st.integers(min_value=0, max_value=1000))
def test_spacious_random_transitions_are_verified(n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    sc = antipodal_swap(n, spacing=4.0)
    res = plan_transition(
        sc.start_m, -sc.start_m[rng.permutation(n)], sc.duration_s * 1.5, ScpConfig(steps=30)
    )
    assert res.verified, res.certificate
    assert res.certificate.satisfies(1.0, 0.8, 0.3)


@pytest.mark.parametrize("n", [24, 60])
def test_antipodal_swap_is_verified(n: int) -> None:
    sc = antipodal_swap(n)
    res = plan_transition(sc.start_m, sc.end_m, sc.duration_s, ScpConfig())
    assert res.verified
    assert res.certificate.min_separation_m >= 1.0
    assert res.certificate.max_speed_mps <= 0.8


def test_ill_posed_transitions_are_refused() -> None:
    sc = antipodal_swap(8)
    with pytest.raises(ScpError, match=r"needs at least .* limit .* binds.*the hull alone could do it in"):
        plan_transition(sc.start_m, sc.end_m, 5.0, ScpConfig())
    crowded = sc.start_m.copy()
    crowded[1] = crowded[0] + 0.1
    with pytest.raises(ScpError, match="apart"):
        plan_transition(crowded, sc.end_m, sc.duration_s, ScpConfig())


def test_certificate_sees_a_crossing_between_samples() -> None:
    # Two vessels swap places between two samples: at the samples they are 2 m apart, in between they meet.
    t = np.array([0.0, 1.0])
    pos = np.array([[[-1.0, 0.0], [1.0, 0.0]], [[1.0, 0.0], [-1.0, 0.0]]])
    cert = certify(Trajectory.from_positions(t, pos))
    assert cert.min_sample_separation_m == pytest.approx(2.0)
    assert cert.min_separation_m == pytest.approx(0.0)
    dist, u = segment_closest(np.array([[-2.0, 1.0]]), np.array([[2.0, 1.0]]))
    assert dist[0] == pytest.approx(1.0) and u[0] == pytest.approx(0.5)
