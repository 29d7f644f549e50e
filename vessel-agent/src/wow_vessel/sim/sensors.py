"""The sensors the agent sees: RTK-GPS at 10 Hz with latency and loss of fix, an IMU at 100 Hz with noise and
bias random walk. No compass: heading must be estimated."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from wow_vessel.backend import GnssFix, ImuSample

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class SensorConfig:
    gnss_rate_hz: float = 10.0
    gnss_latency_s: float = 0.05
    pos_std_m: float = 0.01
    vel_std_mps: float = 0.02
    fix_loss_per_s: float = 0.01
    """Rate at which the fix drops [1/s]."""
    fix_loss_mean_s: float = 1.5
    imu_rate_hz: float = 100.0
    # A BMI088-class MEMS IMU: white noise from the datasheet densities (gyro 0.014 °/s/√Hz, accelerometer
    # 175 µg/√Hz) over a 50 Hz bandwidth, rounded up; bias random walks several times worse than the
    # datasheet's in-run stability, so a warm, vibrating hull is covered.
    gyro_noise_radps: float = 0.002
    """Gyro white noise per sample [rad/s]."""
    gyro_bias_walk: float = 3e-5
    """Gyro bias random walk [rad/s per √s]."""
    accel_noise_mps2: float = 0.015
    """Accelerometer white noise per sample [m/s²]."""
    accel_bias_walk: float = 1e-4
    """Accelerometer bias random walk [m/s² per √s]."""


class Sensors:
    """The sensors of n hulls at once. Times are stamped with each hull's clock offset added (GPS time)."""

    def __init__(self, cfg: SensorConfig, rng: np.random.Generator, n: int = 1) -> None:
        self.cfg, self.rng, self.n = cfg, rng, n
        self.gyro_bias = rng.normal(0, 0.002, n)
        self.accel_bias = rng.normal(0, 0.02, (n, 2))
        self.pending: list[deque[GnssFix]] = [deque() for _ in range(n)]
        self.fix_lost_until = np.full(n, -1.0)

    def gnss(self, t_s: float, pos_m: F64, vel_mps: F64, stamp_offset_s: F64) -> None:
        """Take a GNSS epoch now for every hull; each is delivered after the receiver's latency, or never
        while that receiver has lost its fix."""
        c = self.cfg
        lose = self.rng.random(self.n) < c.fix_loss_per_s / c.gnss_rate_hz
        outage = self.rng.exponential(c.fix_loss_mean_s, self.n)
        pos = pos_m + self.rng.normal(0, c.pos_std_m, (self.n, 2))
        vel = vel_mps + self.rng.normal(0, c.vel_std_mps, (self.n, 2))
        for i in range(self.n):
            if t_s < self.fix_lost_until[i]:
                continue
            if lose[i]:
                self.fix_lost_until[i] = t_s + outage[i]
                continue
            self.pending[i].append(
                GnssFix(t_s + float(stamp_offset_s[i]), pos[i], vel[i], c.pos_std_m, c.vel_std_mps)
            )

    def deliverable(self, i: int, now_stamp_s: float) -> list[GnssFix]:
        """Hull i's fixes whose latency has passed by its clock now."""
        out, queue = [], self.pending[i]
        while queue and queue[0].t_s + self.cfg.gnss_latency_s <= now_stamp_s + 1e-9:
            out.append(queue.popleft())
        return out

    def imu(
        self, t_s: float, yaw_rate_radps: F64, accel_body_mps2: F64, dt_s: float, stamp_offset_s: F64
    ) -> list[ImuSample]:
        c = self.cfg
        walk = math.sqrt(dt_s)
        self.gyro_bias += c.gyro_bias_walk * walk * self.rng.standard_normal(self.n)
        self.accel_bias += c.accel_bias_walk * walk * self.rng.standard_normal((self.n, 2))
        gyro = yaw_rate_radps + self.gyro_bias + c.gyro_noise_radps * self.rng.standard_normal(self.n)
        acc = accel_body_mps2 + self.accel_bias + c.accel_noise_mps2 * self.rng.standard_normal((self.n, 2))
        stamps = t_s + stamp_offset_s
        return [ImuSample(float(stamps[i]), float(gyro[i]), acc[i]) for i in range(self.n)]
