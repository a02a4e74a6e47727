"""Histograms, Hellinger distance and the biomimetic score S.

Following the paper (with its typo fixed: every feature is compared with itself),

    H(X, Y) = (1/sqrt 2) * sqrt(sum_i (sqrt X_i - sqrt Y_i)^2),   I = 1 - H,
    S = (I_D * I_L * I_A * I_P * I_W) ** (1/5),

where X, Y are histograms normalised by their number of samples.

Default histogram settings (``default_bins``): 30 bins per feature over
- ``L`` [0, 0.30] m/s and ``A`` [-15, 15] rad/s: the 95th percentile of |x| in the
  pooled real fish-only trials of papaspyros2019 at 15 FPS (0.27 m/s, 14.1 rad/s),
  rounded up (``derive_ranges`` recomputes this from any data);
- ``P`` [0, 1], its definition domain;
- ``D`` [0, arena diameter] and ``W`` [0, arena half width]: the arena's geometry.
Values outside a range are **clipped** into the first or last bin, not dropped, so a
robot that is faster than any fish is penalised instead of having its samples ignored.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .arena import Arena
from .features import FEATURES, feature_samples
from .trajectory import Trajectory

N_BINS = 30
SPEED_RANGE = (0.0, 0.30)  # m/s
ANGULAR_SPEED_RANGE = (-15.0, 15.0)  # rad/s


@dataclass(frozen=True)
class Bins:
    """Histogram range and bin count per feature."""

    ranges: Mapping[str, tuple[float, float]]
    n_bins: int = N_BINS
    edges: dict[str, np.ndarray] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        missing = set(FEATURES) - set(self.ranges)
        if missing:
            raise ValueError(f"no histogram range for features {sorted(missing)}")
        for k, (lo, hi) in self.ranges.items():
            if not hi > lo:
                raise ValueError(f"feature {k}: empty histogram range ({lo}, {hi})")
        edges = {k: np.linspace(*self.ranges[k], self.n_bins + 1) for k in FEATURES}
        object.__setattr__(self, "edges", edges)

    def count(self, feature: str, samples: np.ndarray) -> np.ndarray:
        """Histogram counts of one feature, out-of-range values clipped to the edge bins."""
        lo, hi = self.ranges[feature]
        x = np.clip(np.asarray(samples, dtype=float), lo, hi)
        idx = np.minimum(((x - lo) * (self.n_bins / (hi - lo))).astype(np.int64),
                         self.n_bins - 1)
        return np.bincount(idx, minlength=self.n_bins).astype(float)

    def counts(self, samples: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Histogram counts of every feature."""
        return {k: self.count(k, samples[k]) for k in FEATURES}

    def to_dict(self) -> dict:
        return {"n_bins": self.n_bins, "ranges": {k: list(v) for k, v in self.ranges.items()}}


def default_bins(arena: Arena, n_bins: int = N_BINS) -> Bins:
    """The documented default histogram settings for an arena."""
    return Bins({
        "D": (0.0, float(arena.max_distance)),
        "L": SPEED_RANGE,
        "A": ANGULAR_SPEED_RANGE,
        "P": (0.0, 1.0),
        "W": (0.0, float(arena.max_wall_distance)),
    }, n_bins)


def derive_ranges(trials: Iterable[Trajectory], q: float = 0.95) -> dict[str, float]:
    """The q-quantile of |L| and |A| over pooled trials: how the defaults were set."""
    trials = list(trials)
    speeds = np.concatenate([t.speed.ravel() for t in trials])
    ang = np.concatenate([np.abs(t.angular_speed).ravel() for t in trials])
    return {"L": float(np.nanquantile(speeds, q)), "A": float(np.nanquantile(ang, q))}


def hellinger(p: np.ndarray, q: np.ndarray) -> float:
    """Hellinger distance between two histograms (normalised here), in [0, 1]."""
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    sp, sq = p.sum(), q.sum()
    if sp <= 0 or sq <= 0:
        raise ValueError("Hellinger distance of an empty histogram")
    h = np.sqrt(np.sum((np.sqrt(p / sp) - np.sqrt(q / sq)) ** 2) / 2.0)
    return float(min(h, 1.0))


def similarity(counts: Mapping[str, np.ndarray], reference: Mapping[str, np.ndarray]
               ) -> dict[str, float]:
    """I = 1 - H per feature and their geometric mean S."""
    out = {k: 1.0 - hellinger(counts[k], reference[k]) for k in FEATURES}
    out["S"] = float(np.prod([out[k] for k in FEATURES]) ** (1.0 / len(FEATURES)))
    return out


def similarity_batch(counts: np.ndarray, reference: Mapping[str, np.ndarray]) -> np.ndarray:
    """``similarity`` for many candidates: counts (P, 5, bins) -> (P, 6) as I_D..I_W, S.

    A candidate with no sample of a feature (a robot that never moves has no heading,
    hence no angular speed) is as dissimilar as can be on it: I = 0.
    """
    ref = np.stack([reference[k] for k in FEATURES])
    ref = np.sqrt(ref / ref.sum(axis=1, keepdims=True))
    total = counts.sum(axis=2, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        h = np.sqrt(((np.sqrt(counts / total) - ref) ** 2).sum(axis=2) / 2.0)
    i = np.where(total[..., 0] > 0, 1.0 - np.minimum(h, 1.0), 0.0)
    return np.column_stack([i, np.prod(i, axis=1) ** (1.0 / len(FEATURES))])


def _check_samples(traj: Trajectory, samples: Mapping[str, np.ndarray]) -> None:
    empty = [k for k in FEATURES if len(samples[k]) == 0]
    if empty:
        raise ValueError(f"{traj.name}: no finite samples for feature(s) {empty}")


class Scorer:
    """Scores trajectories against the pooled histograms of reference fish groups."""

    def __init__(self, reference: Sequence[Trajectory], bins: Bins | None = None):
        if not reference:
            raise ValueError("no reference trials to score against")
        arena = reference[0].arena
        if bins is None:
            if arena is None:
                raise ValueError(f"{reference[0].name}: reference has no arena; fit one")
            bins = default_bins(arena)
        self.bins = bins
        self.trial_counts = [self.bins.counts(group_samples(t)) for t in reference]
        self.reference = {k: np.sum([c[k] for c in self.trial_counts], axis=0) for k in FEATURES}
        self.names = [t.name for t in reference]

    def counts(self, traj: Trajectory, focal: int | str | None = "auto", strict: bool = True
               ) -> dict[str, np.ndarray]:
        """Histogram counts; ``strict`` raises when a feature has no sample (bad data),
        otherwise its histogram is empty (a candidate robot that never moved)."""
        samples = feature_samples(traj, focal)
        if strict:
            _check_samples(traj, samples)
        return self.bins.counts(samples)

    def score(self, traj: Trajectory, focal: int | str | None = "auto") -> dict[str, float]:
        """I per feature and S of one trajectory (robot focal agent, or whole group)."""
        return similarity(self.counts(traj, focal), self.reference)

    def score_counts(self, counts: Mapping[str, np.ndarray]) -> dict[str, float]:
        return similarity(counts, self.reference)

    def reference_without(self, k: int | None) -> dict[str, np.ndarray]:
        """Pooled reference counts leaving trial ``k`` out (all trials for None or when
        there is only one)."""
        if k is None or len(self.trial_counts) < 2:
            return self.reference
        return {f: self.reference[f] - self.trial_counts[k][f] for f in FEATURES}

    def control(self) -> list[dict[str, float]]:
        """Leave-one-out Control: each reference trial against the pool of the others."""
        if len(self.trial_counts) < 2:
            raise ValueError("the Control needs at least two reference trials")
        return [similarity(c, self.reference_without(i)) for i, c in enumerate(self.trial_counts)]


def group_samples(traj: Trajectory) -> dict[str, np.ndarray]:
    """Samples of a trajectory's fish as a whole group (robots left out)."""
    t = traj.fish_only()
    samples = feature_samples(t, focal=None)
    _check_samples(t, samples)
    return samples


def summarise(scores: Sequence[Mapping[str, float]]) -> dict[str, dict[str, float]]:
    """Mean and sample standard deviation of each score over trials."""
    keys = [*FEATURES, "S"]
    arr = np.array([[s[k] for k in keys] for s in scores])
    sd = arr.std(axis=0, ddof=1) if len(arr) > 1 else np.zeros(len(keys))
    return {k: {"mean": float(arr[:, i].mean()), "sd": float(sd[i])} for i, k in enumerate(keys)}

