"""Multi-rate EKF. State [x, y, ψ, u, v, r, b_g, b_ax, b_ay]:
position [m; ENU], heading [rad], body velocity [m/s], yaw rate [rad/s], gyro bias [rad/s] and
accelerometer biases [m/s²; body].

- 100 Hz: the accelerometer drives the body velocity (ν̇ = a − b_a + [v·r, −u·r]); the gyro is a
  measurement of r + b_g.
- 10 Hz: an RTK fix (position and world velocity) updates the state *at its measurement epoch*: the filter
  rolls back to the stored state of that instant, updates, and re-propagates the IMU samples since.
- Heading has no compass: it is observed through the rotation between the body-frame accelerations and
  the world-frame GNSS velocity, so it converges once the boat accelerates.
Covariance updates use the Joseph form and are re-symmetrised; innovation consistency (NIS) is tracked.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
N = 9
X, Y, PSI, U, V, R, BG, BAX, BAY = range(N)
HISTORY_S = 0.5
_DIAG = np.arange(9)


@dataclass(frozen=True)
class EkfNoise:
    accel_mps2: float = 0.05
    """Accelerometer noise as process noise on the body velocity [m/s²]."""
    yaw_accel_radps2: float = 0.5
    """Unmodelled yaw acceleration driving r [rad/s²]."""
    gyro_radps: float = 0.003
    """Gyro measurement noise [rad/s]."""
    gyro_bias_walk: float = 0.0005
    accel_bias_walk: float = 0.002
    pos_floor_m: float = 0.005
    vel_floor_mps: float = 0.01


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


@dataclass
class _Snapshot:
    t_s: float
    x: F64
    p: F64
    accel: F64
    gyro: float


@dataclass
class EkfStats:
    gnss_updates: int = 0
    nis_sum: float = 0.0
    nis_recent: deque[float] = field(default_factory=lambda: deque(maxlen=50))

    @property
    def mean_nis(self) -> float:
        return float(np.mean(self.nis_recent)) if self.nis_recent else 0.0


class Ekf:
    def __init__(self, x0: F64, p0: F64, noise: EkfNoise | None = None) -> None:
        self.x = np.asarray(x0, dtype=np.float64).copy()
        self.p = np.asarray(p0, dtype=np.float64).copy()
        self.noise = noise or EkfNoise()
        self.t_s: float | None = None
        self.history: deque[_Snapshot] = deque()
        self.stats = EkfStats()
        n = self.noise
        rate = np.zeros(N)
        rate[U] = rate[V] = n.accel_mps2**2
        rate[R] = n.yaw_accel_radps2**2
        rate[BG] = n.gyro_bias_walk**2
        rate[BAX] = rate[BAY] = n.accel_bias_walk**2
        self._q_rate = rate
        """Process-noise intensity per state [unit²/s]."""

    # ---- 100 Hz ------------------------------------------------------------------------------------
    def imu(self, t_s: float, gyro_radps: float, accel_mps2: F64) -> None:
        if self.t_s is not None and t_s > self.t_s:
            self._propagate(t_s - self.t_s, accel_mps2)
        self.t_s = t_s
        self._gyro_update(gyro_radps)
        self.history.append(
            _Snapshot(t_s, self.x.copy(), self.p.copy(), np.asarray(accel_mps2).copy(), gyro_radps)
        )
        while self.history and self.history[0].t_s < t_s - HISTORY_S:
            self.history.popleft()

    def _propagate(self, dt: float, accel: F64) -> None:
        x = self.x
        psi, u, v, r = x[PSI], x[U], x[V], x[R]
        ax, ay = accel[0] - x[BAX], accel[1] - x[BAY]
        c, s = math.cos(psi), math.sin(psi)
        new = x.copy()
        new[X] += (c * u - s * v) * dt
        new[Y] += (s * u + c * v) * dt
        new[PSI] = wrap(psi + r * dt)
        new[U] += (ax + v * r) * dt
        new[V] += (ay - u * r) * dt
        f = np.eye(N)
        f[X, PSI] = (-s * u - c * v) * dt
        f[X, U], f[X, V] = c * dt, -s * dt
        f[Y, PSI] = (c * u - s * v) * dt
        f[Y, U], f[Y, V] = s * dt, c * dt
        f[PSI, R] = dt
        f[U, V], f[U, R], f[U, BAX] = r * dt, v * dt, -dt
        f[V, U], f[V, R], f[V, BAY] = -r * dt, -u * dt, -dt
        self.x = new
        self.p = f @ self.p @ f.T
        self.p[_DIAG, _DIAG] += self._q_rate * dt

    def _gyro_update(self, gyro: float) -> None:
        """Scalar update for z = r + b_g: no matrix inverse, and the Joseph form reduces to rank-one terms."""
        p = self.p
        ph = p[:, R] + p[:, BG]
        s = ph[R] + ph[BG] + self.noise.gyro_radps**2
        k = ph / s
        self.x = self.x + k * (gyro - self.x[R] - self.x[BG])
        # Joseph form for a scalar measurement: P − k·hᵀP − P·h·kᵀ + k·(hᵀPh + r)·kᵀ.
        p = p - np.outer(k, ph) - np.outer(ph, k) + np.outer(k, k) * s
        self.p = (p + p.T) / 2

    # ---- 10 Hz -------------------------------------------------------------------------------------
    def gnss(
        self, t_s: float, pos_m: F64, vel_mps: F64, pos_std_m: float, vel_std_mps: float
    ) -> float | None:
        """Fuse a fix taken at t_s (possibly in the past); returns its NIS, or None when it is too old."""
        snap = self._rollback(t_s)
        if snap is None:
            return None
        later = [s for s in self.history if s.t_s > snap.t_s]
        nis = self._gnss_update(pos_m, vel_mps, pos_std_m, vel_std_mps)
        # Re-propagate from the fix epoch through the IMU samples that arrived since, rebuilding the history.
        t = snap.t_s
        self.history = deque(s for s in self.history if s.t_s <= snap.t_s)
        self.history[-1] = _Snapshot(t, self.x.copy(), self.p.copy(), snap.accel, snap.gyro)
        for s in later:
            self._propagate(s.t_s - t, s.accel)
            self._gyro_update(s.gyro)
            t = s.t_s
            self.history.append(_Snapshot(t, self.x.copy(), self.p.copy(), s.accel, s.gyro))
        self.t_s = t
        return nis

    def _rollback(self, t_s: float) -> _Snapshot | None:
        best = None
        for snap in self.history:
            if snap.t_s <= t_s + 1e-9:
                best = snap
        if best is None:
            return None
        self.x, self.p = best.x.copy(), best.p.copy()
        return best

    def _gnss_update(self, pos: F64, vel: F64, pos_std: float, vel_std: float) -> float:
        x = self.x
        psi, u, v = x[PSI], x[U], x[V]
        c, s = math.cos(psi), math.sin(psi)
        predicted = np.array([x[X], x[Y], c * u - s * v, s * u + c * v])
        h = np.zeros((4, N))
        h[0, X] = h[1, Y] = 1.0
        h[2, PSI], h[2, U], h[2, V] = -s * u - c * v, c, -s
        h[3, PSI], h[3, U], h[3, V] = c * u - s * v, s, c
        ps = max(pos_std, self.noise.pos_floor_m) ** 2
        vs = max(vel_std, self.noise.vel_floor_mps) ** 2
        r = np.diag([ps, ps, vs, vs])
        innovation = np.concatenate([pos, vel]) - predicted
        nis = self._update(h, innovation, r)
        self.stats.gnss_updates += 1
        self.stats.nis_sum += nis
        self.stats.nis_recent.append(nis)
        return nis

    def _update(self, h: F64, innovation: F64, r: F64) -> float:
        s = h @ self.p @ h.T + r
        s_inv = np.linalg.inv(s)
        k = self.p @ h.T @ s_inv
        self.x = self.x + k @ innovation
        self.x[PSI] = wrap(float(self.x[PSI]))
        i_kh = np.eye(N) - k @ h
        p = i_kh @ self.p @ i_kh.T + k @ r @ k.T  # Joseph form: stays symmetric positive-definite
        self.p = (p + p.T) / 2
        return float(innovation @ s_inv @ innovation)

    # ---- outputs -----------------------------------------------------------------------------------
    @property
    def heading_std_rad(self) -> float:
        return math.sqrt(max(self.p[PSI, PSI], 0.0))

    @property
    def position_std_m(self) -> float:
        return math.sqrt(max((self.p[X, X] + self.p[Y, Y]) / 2, 0.0))


def initial_covariance(heading_std_rad: float, pos_std_m: float = 0.05) -> F64:
    return np.diag(
        [pos_std_m**2, pos_std_m**2, heading_std_rad**2, 0.05**2, 0.05**2, 0.05**2, 0.01**2, 0.05**2, 0.05**2]
    )
