"""Navigation: the heading bank until the heading is found, then one EKF. Knows nothing of control."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from wow_vessel.backend import GnssFix, ImuSample
from wow_vessel.estimation.ekf import Ekf, EkfNoise, initial_covariance, initial_state
from wow_vessel.estimation.init import HeadingBank

F64 = npt.NDArray[np.float64]


class Navigator:
    def __init__(self, noise: EkfNoise | None = None, heading_rad: float | None = None) -> None:
        """With heading_rad the heading is known (a warm restart); without it the bank searches for it."""
        self.noise = noise
        self._known_heading = heading_rad
        self.ekf: Ekf | None = None
        self.bank: HeadingBank | None = None

    @property
    def ready(self) -> bool:
        return self.ekf is not None

    def restart(self) -> None:
        """Forget the estimate and search for the heading again from the next fix. After a divergence the
        old heading is no hint: a filter that went non-finite had stopped meaning anything before it did."""
        self._known_heading = None
        self.ekf = None
        self.bank = None

    def imu(self, s: ImuSample) -> None:
        if self.ekf is not None:
            self.ekf.imu(s.t_s, s.gyro_z_radps, s.accel_mps2)
        elif self.bank is not None:
            self.bank.imu(s.t_s, s.gyro_z_radps, s.accel_mps2)

    def gnss(self, fix: GnssFix) -> None:
        if self.ekf is not None:
            self.ekf.gnss(fix.t_s, fix.pos_m, fix.vel_mps, fix.pos_std_m, fix.vel_std_mps)
            return
        if self.bank is None:
            self._start(fix)
            return
        self.bank.gnss(fix.t_s, fix.pos_m, fix.vel_mps, fix.pos_std_m, fix.vel_std_mps)
        self.ekf = self.bank.chosen()
        if self.ekf is not None:
            self.bank = None

    def _start(self, fix: GnssFix) -> None:
        if self._known_heading is None:
            self.bank = HeadingBank(fix.pos_m, self.noise)
            return
        x0 = initial_state(float(fix.pos_m[0]), float(fix.pos_m[1]), self._known_heading)
        self.ekf = Ekf(x0, initial_covariance(0.05), self.noise)

    def pose(self) -> F64:
        """[x, y, ψ, u, v, r]; only meaningful when ready."""
        return self.ekf.pose() if self.ekf is not None else np.zeros(6)

    @property
    def accel_bias(self) -> F64:
        return self.ekf.accel_bias if self.ekf is not None else np.zeros(2)

    @property
    def position_std_m(self) -> float:
        return self.ekf.position_std_m if self.ekf is not None else 10.0

    @property
    def heading_rad(self) -> float:
        return float(self.ekf.x[2]) if self.ekf is not None else 0.0

    @property
    def heading_std_rad(self) -> float:
        return self.ekf.heading_std_rad if self.ekf is not None else float(np.pi)
