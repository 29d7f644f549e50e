"""Multi-rate EKF for a boat with no compass.

State [x, y, ψ, u, v, b_g, b_ax, b_ay]: position [m; local ENU], heading [rad; CCW from east], body velocity
[m/s], gyro bias [rad/s] and accelerometer biases [m/s²; body]. The yaw rate r of the pose is the
bias-corrected gyro, so the reported pose is x = [x, y, ψ, u, v, r].

- 100 Hz: the IMU is the process input. The gyro turns the heading, the accelerometer drives the body
  velocity (ν̇ = a − b_a + [v·r, −u·r]). Only the state moves at this rate: a 0.1 s step of the covariance
  with one Jacobian differs from ten 0.01 s steps by far less than the noise, at a tenth of the cost.
- 10 Hz: an RTK fix (position and world velocity) updates the state *at its measurement epoch*. The filter
  takes the stored state of that instant, brings the covariance to it, updates, and re-integrates the IMU
  samples that arrived since.
- Heading is observed through the rotation between the body-frame accelerations the IMU measures and the
  world-frame accelerations the fixes reveal, so it converges once the boat is pushed about.
Covariance updates use the Joseph form and are re-symmetrised; innovation consistency (NIS) is tracked.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
N = 8
X, Y, PSI, U, V, BG, BAX, BAY = range(N)
HISTORY_SAMPLES = 64
"""IMU samples kept for late fixes: 0.64 s at 100 Hz, where RTK latency is ~50 ms [1]."""
MAX_COV_STEP_S = 0.15
"""Longest covariance step without a fix before the covariance is brought forward anyway [s]."""
FIX_LAG_S = 0.1
"""A fix is expected at most this late [s]."""
_DIAG = np.arange(N)
_EYE = np.eye(N)


@dataclass(frozen=True)
class EkfNoise:
    """Sensor and process noise. Defaults match a BMI088-class MEMS IMU sampled at 100 Hz."""

    accel_mps2: float = 0.015
    """Accelerometer white noise per sample [m/s²]."""
    gyro_radps: float = 0.002
    """Gyro white noise per sample [rad/s]."""
    imu_dt_s: float = 0.01
    """IMU sample period, which turns per-sample noise into a noise intensity [s]."""
    gyro_bias_walk: float = 3e-5
    """Gyro bias random walk [rad/s per √s]."""
    accel_bias_walk: float = 1e-4
    """Accelerometer bias random walk [m/s² per √s]."""
    unmodelled_accel_mps2: float = 0.001
    """Slack for what the planar model leaves out (roll and pitch leaking into the accelerometer) [m/s²]."""
    pos_floor_m: float = 0.005
    vel_floor_mps: float = 0.01


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


@dataclass(slots=True)
class _Sample:
    t_s: float
    x: F64
    gyro: float
    accel: tuple[float, float]


@dataclass
class EkfStats:
    gnss_updates: int = 0
    stale_fixes: int = 0
    nis_recent: deque[float] = field(default_factory=lambda: deque(maxlen=50))

    @property
    def mean_nis(self) -> float:
        return float(np.mean(self.nis_recent)) if self.nis_recent else 0.0


def _integrate(x: F64, gyro: float, accel: tuple[float, float], dt: float) -> F64:
    """One IMU step of the state (plain floats: this runs at 100 Hz)."""
    px, py, psi, u, v, bg, bax, bay = x.tolist()
    r = gyro - bg
    c, s = math.cos(psi), math.sin(psi)
    ax, ay = accel[0] - bax, accel[1] - bay
    return np.array(
        [
            px + (c * u - s * v) * dt,
            py + (s * u + c * v) * dt,
            psi + r * dt,
            u + (ax + v * r) * dt,
            v + (ay - u * r) * dt,
            bg,
            bax,
            bay,
        ]
    )


class Ekf:
    def __init__(self, x0: F64, p0: F64, noise: EkfNoise | None = None) -> None:
        self.noise = noise or EkfNoise()
        self.p = np.asarray(p0, dtype=np.float64).copy()
        self._x = np.asarray(x0, dtype=np.float64).copy()
        self.t_s: float | None = None
        """Time of the newest IMU sample [s; GPS time]."""
        self._p_t_s: float | None = None
        """The epoch the covariance belongs to [s; GPS time]."""
        self.history: deque[_Sample] = deque(maxlen=HISTORY_SAMPLES)
        self.stats = EkfStats()
        self._gyro = 0.0
        n = self.noise
        rate = np.zeros(N)
        rate[U] = rate[V] = n.accel_mps2**2 * n.imu_dt_s + n.unmodelled_accel_mps2**2
        rate[PSI] = n.gyro_radps**2 * n.imu_dt_s
        rate[BG] = n.gyro_bias_walk**2
        rate[BAX] = rate[BAY] = n.accel_bias_walk**2
        self._q_rate = rate
        """Process-noise intensity per state [unit²/s]."""

    # ---- 100 Hz ------------------------------------------------------------------------------------
    def imu(self, t_s: float, gyro_radps: float, accel_mps2: F64) -> None:
        accel = (float(accel_mps2[0]), float(accel_mps2[1]))
        if self.t_s is None:
            self._p_t_s = t_s
        elif t_s > self.t_s:
            last = self.history[-1] if self.history else None
            g, a = (last.gyro, last.accel) if last else (gyro_radps, accel)
            self._x = _integrate(self._x, g, a, t_s - self.t_s)
        self.t_s = t_s
        self._gyro = gyro_radps
        self.history.append(_Sample(t_s, self._x, gyro_radps, accel))
        if self._p_t_s is not None and t_s - self._p_t_s > MAX_COV_STEP_S + FIX_LAG_S:
            # No fix for a while: the uncertainty must still grow, or the next fix would be over-trusted.
            # It is brought only to FIX_LAG_S ago, so the next fix (that old) still lands after it.
            idx = self._index_at(t_s - FIX_LAG_S)
            if idx is not None:
                base = self.history[idx]
                self._propagate_cov(base.x, base.t_s - self._p_t_s, base.gyro)
                self._p_t_s = base.t_s

    # ---- 10 Hz -------------------------------------------------------------------------------------
    def gnss(
        self, t_s: float, pos_m: F64, vel_mps: F64, pos_std_m: float, vel_std_mps: float
    ) -> float | None:
        """Fuse a fix taken at t_s (GPS time of its epoch); returns its NIS, or None when it is too old."""
        idx = self._index_at(t_s) if self._p_t_s is not None else None
        if idx is None or self._p_t_s is None:
            self.stats.stale_fixes += 1
            return None
        base = self.history[idx]
        x_e = _integrate(base.x, base.gyro, base.accel, t_s - base.t_s) if t_s > base.t_s else base.x
        # A fix a little older than the covariance's epoch (after an outage) is fused with the newer,
        # slightly larger covariance: conservative, and better than throwing the fix away.
        self._propagate_cov(x_e, t_s - self._p_t_s, base.gyro)
        x_e, nis = self._gnss_update(x_e, pos_m, vel_mps, pos_std_m, vel_std_mps)
        self._p_t_s = max(t_s, self._p_t_s)
        self._replay(idx, t_s, x_e)
        return nis

    def _index_at(self, t_s: float) -> int | None:
        """The newest stored sample taken at or before t_s."""
        for i in range(len(self.history) - 1, -1, -1):
            if self.history[i].t_s <= t_s + 1e-9:
                return i
        return None

    def _replay(self, idx: int, t_e: float, x_e: F64) -> None:
        """Re-integrate the IMU samples after the fix epoch from the corrected state."""
        samples = list(self.history)
        base = samples[idx]
        if t_e > base.t_s + 1e-9:  # the epoch fell between two IMU samples: it becomes a sample of its own
            idx += 1
            samples.insert(idx, _Sample(t_e, x_e, base.gyro, base.accel))
        else:
            samples[idx] = _Sample(base.t_s, x_e, base.gyro, base.accel)
        x, prev = x_e, samples[idx]
        for i in range(idx + 1, len(samples)):
            s = samples[i]
            x = _integrate(x, prev.gyro, prev.accel, s.t_s - prev.t_s)
            samples[i] = prev = _Sample(s.t_s, x, s.gyro, s.accel)
        self.history = deque(samples, maxlen=HISTORY_SAMPLES)
        self._x = samples[-1].x

    def _propagate_cov(self, x: F64, dt: float, gyro: float) -> None:
        if dt <= 0:
            return
        _, _, psi, u, v, bg, _, _ = x.tolist()
        r = gyro - bg
        c, s = math.cos(psi), math.sin(psi)
        a = np.zeros((N, N))
        a[X, PSI], a[X, U], a[X, V] = -s * u - c * v, c, -s
        a[Y, PSI], a[Y, U], a[Y, V] = c * u - s * v, s, c
        a[PSI, BG] = -1.0
        a[U, V], a[U, BG], a[U, BAX] = r, -v, -1.0
        a[V, U], a[V, BG], a[V, BAY] = -r, u, -1.0
        ad = a * dt
        f = _EYE + ad + ad @ ad / 2
        p = f @ self.p @ f.T
        p[_DIAG, _DIAG] += self._q_rate * dt
        self.p = (p + p.T) / 2

    def _gnss_update(self, x: F64, pos: F64, vel: F64, pos_std: float, vel_std: float) -> tuple[F64, float]:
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
        s_mat = h @ self.p @ h.T + r
        s_inv = np.linalg.inv(s_mat)
        k = self.p @ h.T @ s_inv
        x = x + k @ innovation
        x[PSI] = wrap(float(x[PSI]))
        i_kh = _EYE - k @ h
        p = i_kh @ self.p @ i_kh.T + k @ r @ k.T  # Joseph form: stays symmetric positive-definite
        self.p = (p + p.T) / 2
        nis = float(innovation @ s_inv @ innovation)
        self.stats.gnss_updates += 1
        self.stats.nis_recent.append(nis)
        return x, nis

    # ---- outputs -----------------------------------------------------------------------------------
    @property
    def x(self) -> F64:
        """The full filter state at the newest IMU sample."""
        return self._x

    def pose(self) -> F64:
        """x = [x, y, ψ, u, v, r] at the newest IMU sample ([m; ENU], [rad], [m/s; body], [rad/s])."""
        x = self._x
        return np.array([x[X], x[Y], x[PSI], x[U], x[V], self._gyro - x[BG]])

    @property
    def accel_bias(self) -> F64:
        return self._x[BAX : BAY + 1]

    @property
    def heading_std_rad(self) -> float:
        return math.sqrt(max(self.p[PSI, PSI], 0.0))

    @property
    def position_std_m(self) -> float:
        return math.sqrt(max((self.p[X, X] + self.p[Y, Y]) / 2, 0.0))


def initial_state(x_m: float, y_m: float, heading_rad: float) -> F64:
    x = np.zeros(N)
    x[X], x[Y], x[PSI] = x_m, y_m, heading_rad
    return x


def initial_covariance(heading_std_rad: float, pos_std_m: float = 0.05) -> F64:
    return np.diag(
        [pos_std_m**2, pos_std_m**2, heading_std_rad**2, 0.05**2, 0.05**2, 0.003**2, 0.03**2, 0.03**2]
    )
