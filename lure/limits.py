"""Bounds on the robot's motion, from real fish data.

The defaults are the 99th percentiles of |x| over the pooled real fish-only trials of
papaspyros2019 at 15 FPS (``derive_limits`` recomputes them from any trials):
linear speed 0.43 m/s, change of linear speed 0.20 m/s per frame, angular speed
21 rad/s and change of angular speed 22.6 rad/s per frame (angular figures from
frames faster than 2 cm/s, where the path gives a reliable heading). The controller's
two outputs in (-1, 1) are scaled by the per-frame changes; speeds are then clipped
to [0, v_max] and [-w_max, w_max].
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass

import numpy as np

from .trajectory import Trajectory


@dataclass(frozen=True)
class MotionLimits:
    v_max: float = 0.43  # m/s
    dv_max: float = 0.20  # m/s per frame
    w_max: float = 21.0  # rad/s
    dw_max: float = 22.6  # rad/s per frame

    def array(self) -> np.ndarray:
        return np.array([self.v_max, self.dv_max, self.w_max, self.dw_max])

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


def derive_limits(trials: Iterable[Trajectory], q: float = 0.99,
                  min_speed: float = 0.02) -> MotionLimits:
    """Quantile ``q`` of |speed|, |d speed|, |angular speed|, |d angular speed|."""
    v, dv, w, dw = [], [], [], []
    for t in trials:
        s, a = t.speed, np.where(t.speed > min_speed, t.angular_speed, np.nan)
        v.append(s.ravel())
        dv.append(np.diff(s, axis=0).ravel())
        w.append(a.ravel())
        dw.append(np.diff(a, axis=0).ravel())
    qs = [float(np.nanquantile(np.abs(np.concatenate(x)), q)) for x in (v, dv, w, dw)]
    return MotionLimits(*qs)
