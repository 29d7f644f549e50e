"""SCP settings."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ScpConfig:
    steps: int = 60
    """Time steps K of the discretisation [1]."""
    r_safe_m: float = 1.0
    """Required centre-to-centre distance [m]."""
    v_max_mps: float = 0.8
    """Speed limit [m/s]."""
    a_max_mps2: float = 0.3
    """Acceleration limit [m/s²]."""
    slots: int = 4
    """Neighbours a vessel can be constrained against per interval [1]."""
    max_iter: int = 40
    """SCP iterations at most [1]."""
    trust_m: float = 3.0
    """Trust region per iteration [m]; pairs farther than R + 2√2·trust cannot collide within an iteration."""
    tol_m: float = 0.02
    """Converged when no knot moves more than this [m] …"""
    rel_tol: float = 0.005
    """… or an iteration lowers the control effort by less than this fraction [1]."""
    slack_penalty: float = 1e4
    """Quadratic penalty weight on constraint violation [1/m²]."""
    detour_rounds: int = 24
    """Rounds of keep-right detour seeding before the first QP [1]."""
    eps: float = 1e-3
    """OSQP absolute and relative tolerance [1]."""
    prox_weight: float = 0.05
    """Proximal weight pulling each iterate towards the previous one [1/s³-equivalent]."""
