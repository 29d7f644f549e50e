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
    def __init__(self, cfg: SensorConfig, rng: np.random.Generator) -> None:
        self.cfg, self.rng = cfg, rng
        self.gyro_bias = float(rng.normal(0, 0.002))
        self.accel_bias = rng.normal(0, 0.02, 2)
        self.pending: deque[GnssFix] = deque()
        self.fix_lost_until = -1.0

    def gnss(self, t_s: float, pos_m: F64, vel_mps: F64) -> None:
        """Take a GNSS epoch now; it is delivered after the receiver's latency (or never, without a fix)."""
        c = self.cfg
        if t_s < self.fix_lost_until:
            return
        if self.rng.random() < c.fix_loss_per_s / c.gnss_rate_hz:
            self.fix_lost_until = t_s + float(self.rng.exponential(c.fix_loss_mean_s))
            return
        self.pending.append(
            GnssFix(
                t_s,
                pos_m + self.rng.normal(0, c.pos_std_m, 2),
                vel_mps + self.rng.normal(0, c.vel_std_mps, 2),
                c.pos_std_m,
                c.vel_std_mps,
            )
        )

    def deliverable(self, now_s: float) -> list[GnssFix]:
        out = []
        while self.pending and self.pending[0].t_s + self.cfg.gnss_latency_s <= now_s + 1e-9:
            out.append(self.pending.popleft())
        return out

    def imu(self, t_s: float, yaw_rate_radps: float, accel_body_mps2: F64, dt_s: float) -> ImuSample:
        c = self.cfg
        self.gyro_bias += c.gyro_bias_walk * math.sqrt(dt_s) * float(self.rng.standard_normal())
        self.accel_bias += c.accel_bias_walk * math.sqrt(dt_s) * self.rng.standard_normal(2)
        gyro = yaw_rate_radps + self.gyro_bias + c.gyro_noise_radps * float(self.rng.standard_normal())
        acc = accel_body_mps2 + self.accel_bias + c.accel_noise_mps2 * self.rng.standard_normal(2)
        return ImuSample(t_s, gyro, acc)
