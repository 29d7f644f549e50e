"""Heading from nothing: a bank of EKFs, one per initial heading hypothesis, scored by innovation.

With no compass the first heading is unknown. Each hypothesis runs the same measurements; once the boat has
moved, the true one explains the GNSS velocities and the others do not. The bank hands over its best filter
when that one is clearly ahead.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from wow_vessel.estimation.ekf import Ekf, EkfNoise, initial_covariance, initial_state, wrap

F64 = npt.NDArray[np.float64]
HYPOTHESES = 8
MIN_UPDATES = 20
"""At least two seconds of fixes before choosing [1]."""
MARGIN = 3.0
"""The winner's summed NIS must be this many times smaller than the runner-up's [1] …"""
AGREE_RAD = 0.1
"""… or the runner-up must have reached the same heading [rad]."""
CONSISTENT_NIS = 4.0
"""Expected NIS of a 4-dimensional fix [1]."""
PRUNE = 20.0
"""A hypothesis whose summed NIS is this many times the best one's is dropped: it will not come back [1]."""


class HeadingBank:
    def __init__(self, pos_m: F64, noise: EkfNoise | None = None) -> None:
        spread = 2 * math.pi / HYPOTHESES
        self.filters = [
            Ekf(
                initial_state(float(pos_m[0]), float(pos_m[1]), -math.pi + i * spread),
                initial_covariance(spread / 2),
                noise,
            )
            for i in range(HYPOTHESES)
        ]
        self.scores = np.zeros(HYPOTHESES)

    def imu(self, t_s: float, gyro: float, accel: F64) -> None:
        for f in self.filters:
            f.imu(t_s, gyro, accel)

    def gnss(self, t_s: float, pos: F64, vel: F64, pos_std: float, vel_std: float) -> None:
        for i, f in enumerate(self.filters):
            nis = f.gnss(t_s, pos, vel, pos_std, vel_std)
            if nis is not None:
                self.scores[i] += nis
        self._prune()

    def _prune(self) -> None:
        """Drop hopeless hypotheses (keeping two at least): the bank costs little after its first seconds."""
        if len(self.filters) <= 2 or self.filters[0].stats.gnss_updates < MIN_UPDATES:
            return
        best = float(np.min(self.scores))
        keep = [i for i in np.argsort(self.scores) if self.scores[i] <= PRUNE * max(best, 1.0)]
        keep = sorted(keep if len(keep) >= 2 else list(np.argsort(self.scores)[:2]))
        self.filters = [self.filters[i] for i in keep]
        self.scores = self.scores[keep]

    def chosen(self) -> Ekf | None:
        """The winning filter once the evidence is clear, else None."""
        if self.filters[0].stats.gnss_updates < MIN_UPDATES:
            return None
        order = np.argsort(self.scores)
        best, second = self.filters[int(order[0])], self.filters[int(order[1])]
        # Neighbouring hypotheses may both have converged onto the truth: agreement counts as evidence too.
        agree = abs(wrap(float(best.x[2] - second.x[2]))) < AGREE_RAD
        clear = self.scores[order[1]] > MARGIN * self.scores[order[0]]
        consistent = best.stats.mean_nis < 4 * CONSISTENT_NIS
        return best if consistent and (clear or agree) else None
