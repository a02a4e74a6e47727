"""Fast scoring of many robot paths in one trial: the evaluation's hot path.

The fish-only parts of the features (fish-fish distances, the fish's heading sums for
the polarisation) are counted once per trial; a numba kernel computes the robot's own
samples with exactly the scheme of ``lure.trajectory`` and ``lure.features`` and bins
them, in parallel over the population. Tests check that ``FocalScorer`` equals the
general ``Scorer.score`` on the trial with the robot in it.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from numba import prange

from .features import FEATURES, finite, heading_sums, pair_distances
from .geometry import arena_code, nearest_wall
from .jit import kernel
from .score import Scorer, similarity_batch
from .trajectory import FISH, MIN_HEADING_SPEED, ROBOT, Trajectory

D, L, A, P, W = range(5)


@kernel(inline=True)
def _bin(out: np.ndarray, f: int, x: float, lo: np.ndarray, hi: np.ndarray, nb: int) -> None:
    if x == x:
        x = min(max(x, lo[f]), hi[f])
        k = int((x - lo[f]) * (nb / (hi[f] - lo[f])))
        out[f, min(k, nb - 1)] += 1.0


@kernel(inline=True)
def _wrap(a: float) -> float:
    """``lure.trajectory.wrap_angle`` for a difference of two angles in (-pi, pi]."""
    if a > math.pi:
        return a - 2.0 * math.pi
    if a <= -math.pi:
        return a + 2.0 * math.pi
    return a


@kernel(inline=True)
def _heading(p: np.ndarray, t: int, inv: float) -> tuple[float, float]:
    """Speed and heading at frame t by the central-difference scheme (NaN propagates)."""
    n = p.shape[0]
    a, b = max(t - 1, 0), min(t + 1, n - 1)
    f = inv / (b - a)
    vx, vy = (p[b, 0] - p[a, 0]) * f, (p[b, 1] - p[a, 1]) * f
    s = math.sqrt(vx * vx + vy * vy)
    h = math.atan2(vy, vx) if s >= MIN_HEADING_SPEED else np.nan
    return s, h


@kernel(parallel=True)
def robot_counts(paths: np.ndarray, fish: np.ndarray, csum: np.ndarray, ssum: np.ndarray,
                 nh: np.ndarray, akind: int, ap: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                 nb: int, dt: float, out: np.ndarray) -> None:
    """Histogram counts (P, 5, nb) of the robot's samples (fish-fish D not included)."""
    n_frames, m = paths.shape[1], fish.shape[1]
    inv = 1.0 / dt
    for i in prange(paths.shape[0]):
        p = paths[i]
        o = out[i]
        o[:, :] = 0.0
        hs = np.empty(n_frames)
        for t in range(n_frames):
            s, h = _heading(p, t, inv)
            hs[t] = h
            _bin(o, L, s, lo, hi, nb)
            x, y = p[t, 0], p[t, 1]
            if x == x and y == y:
                _bin(o, W, nearest_wall(x, y, akind, ap)[0], lo, hi, nb)
                for j in range(m):
                    dx, dy = x - fish[t, j, 0], y - fish[t, j, 1]
                    _bin(o, D, math.sqrt(dx * dx + dy * dy), lo, hi, nb)
            c, sn, k = csum[t], ssum[t], nh[t]
            if h == h:
                c, sn, k = c + math.cos(h), sn + math.sin(h), k + 1
            if k >= 2:
                _bin(o, P, math.sqrt(c * c + sn * sn) / k, lo, hi, nb)
        if n_frames >= 2:
            for t in range(n_frames):
                a, b = max(t - 1, 0), min(t + 1, n_frames - 1)
                _bin(o, A, _wrap(hs[b] - hs[a]) * (inv / (b - a)), lo, hi, nb)


class FocalScorer:
    """Scores robot paths (P, T, 2) replacing agent ``focal`` of ``trial``.

    ``exclude``: index of ``trial`` among the scorer's reference trials, left out of the
    reference pool (as the Control leaves each trial out), so the robot is never compared
    with the very fish it replaces.
    """

    def __init__(self, scorer: Scorer, trial: Trajectory, focal: int, exclude: int | None = None):
        self.scorer, self.trial, self.focal = scorer, trial, focal
        self.reference = scorer.reference_without(exclude)
        self.others = [i for i in range(trial.n_agents) if i != focal]
        fish = trial.agents(self.others)
        self.fish_xy = np.ascontiguousarray(fish.positions)
        bins = scorer.bins
        self.d_fish = bins.count("D", finite(pair_distances(fish.positions)))
        self.cos_sum, self.sin_sum, self.n_heading = heading_sums(fish.heading)
        self.n_heading = self.n_heading.astype(np.int64)
        self.lo = np.array([bins.ranges[k][0] for k in FEATURES], dtype=float)
        self.hi = np.array([bins.ranges[k][1] for k in FEATURES], dtype=float)
        self.arena = arena_code(trial.arena)

    def robot_trajectory(self, robot_xy: np.ndarray, others_xy: np.ndarray | None = None
                         ) -> Trajectory:
        """The trial with the focal fish replaced by the robot path (T, 2) (and the other
        agents by ``others_xy`` (T, M, 2) when they were simulated)."""
        pos = self.trial.positions.copy()
        pos[:, self.focal] = robot_xy
        if others_xy is not None:
            pos[:, self.others] = others_xy
        roles = [FISH] * self.trial.n_agents
        roles[self.focal] = ROBOT
        return replace(self.trial, positions=pos, roles=tuple(roles), quality=None,
                       provenance={**self.trial.provenance, "robot_replaces": self.focal})

    def counts(self, paths: np.ndarray) -> np.ndarray:
        """Histogram counts (P, 5, bins) of the group with each robot path in it."""
        paths = np.asarray(paths, dtype=np.float64)
        paths = np.ascontiguousarray(paths[None] if paths.ndim == 2 else paths)
        nb = self.scorer.bins.n_bins
        out = np.empty((paths.shape[0], len(FEATURES), nb))
        robot_counts(paths, self.fish_xy, self.cos_sum, self.sin_sum, self.n_heading,
                     self.arena[0], self.arena[1], self.lo, self.hi, nb, self.trial.dt, out)
        out[:, D] += self.d_fish
        return out

    def score_batch(self, paths: np.ndarray) -> np.ndarray:
        """(P, 6): I_D, I_L, I_A, I_P, I_W and S of each robot path."""
        return similarity_batch(self.counts(paths), self.reference)

    def score(self, robot_xy: np.ndarray) -> dict[str, float]:
        row = self.score_batch(np.asarray(robot_xy)[None])[0]
        return dict(zip((*FEATURES, "S"), map(float, row), strict=True))
