"""The trajectory type every part of lure reads and writes.

Positions are ``(T, N, 2)`` in metres, ``NaN`` where an agent is unknown. Derived
quantities use one finite-difference scheme, second-order central differences
(one-sided first-order at the two ends), for every agent, fish or robot alike:

- velocity  ``v[t] = (x[t+1] - x[t-1]) / (2 dt)``  (``x[1]-x[0]`` / ``x[T-1]-x[T-2]``
  over ``dt`` at the ends);
- heading   ``theta[t] = atan2(v_y, v_x)`` — from the path, never from a tracker's
  angle (head/tail flips); undefined (NaN) where the speed is below 1e-6 m/s;
- linear speed ``|v[t]|``;
- angular speed ``wrap(theta[t+1] - theta[t-1]) / (2 dt)`` with ``wrap`` to (-pi, pi]
  applied to the heading difference *before* dividing by ``dt``.

A NaN anywhere in a stencil makes the derived value NaN: gaps are left out of every
statistic, never filled with zeros. ``fill_gaps`` interpolates short NaN runs.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

import numpy as np

from .arena import Arena

FISH = "fish"
ROBOT = "robot"
MIN_HEADING_SPEED = 1e-6  # m/s; below this the path gives no heading


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Wrap angles to (-pi, pi]."""
    w = np.mod(np.asarray(a) + np.pi, 2 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def central_difference(x: np.ndarray, dt: float) -> np.ndarray:
    """Time derivative along axis 0 with the module's scheme (NaN propagates)."""
    x = np.asarray(x, dtype=float)
    d = np.empty_like(x)
    if len(x) < 2:
        d.fill(np.nan)
        return d
    d[1:-1] = (x[2:] - x[:-2]) / (2 * dt)
    d[0] = (x[1] - x[0]) / dt
    d[-1] = (x[-1] - x[-2]) / dt
    return d


def interpolate_gaps(positions: np.ndarray, max_gap: int) -> np.ndarray:
    """Linearly interpolate NaN runs of at most ``max_gap`` frames, per agent.

    Runs touching the start or end of the recording, and longer runs, stay NaN.
    """
    out = np.array(positions, dtype=float, copy=True)
    if max_gap <= 0:
        return out
    t_idx = np.arange(out.shape[0])
    missing = ~np.isfinite(out).all(axis=-1)  # (T, N)
    for j in np.flatnonzero(missing.any(axis=0)):
        m = missing[:, j]
        good = ~m
        if good.sum() < 2:
            continue
        edges = np.diff(np.concatenate([[0], m.astype(np.int8), [0]]))
        starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        fill = np.zeros_like(m)
        for s, e in zip(starts, ends, strict=True):
            if s > 0 and e < len(m) and e - s <= max_gap:
                fill[s:e] = True
        if fill.any():
            for k in range(2):
                out[fill, j, k] = np.interp(t_idx[fill], t_idx[good], out[good, j, k])
    out[~np.isfinite(out).all(axis=-1)] = np.nan
    return out


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Tracked or simulated positions of N agents over T frames."""

    positions: np.ndarray
    fps: float
    arena: Arena | None = None
    roles: tuple[str, ...] = ()
    provenance: dict[str, Any] = field(default_factory=dict)
    identities: bool = True
    quality: np.ndarray | None = None  # (T, N) tracker confidence, e.g. idTracker ProbId

    def __post_init__(self) -> None:
        pos = np.asarray(self.positions, dtype=float)
        if pos.ndim != 3 or pos.shape[-1] != 2:
            raise ValueError(f"positions must have shape (T, N, 2), got {pos.shape}")
        if not (np.isfinite(self.fps) and self.fps > 0):
            raise ValueError(f"fps must be positive, got {self.fps}")
        object.__setattr__(self, "positions", pos)
        roles = tuple(self.roles) if self.roles else (FISH,) * pos.shape[1]
        if len(roles) != pos.shape[1]:
            raise ValueError(f"{len(roles)} roles for {pos.shape[1]} agents")
        bad = set(roles) - {FISH, ROBOT}
        if bad:
            raise ValueError(f"unknown roles {sorted(bad)} (expected 'fish' or 'robot')")
        object.__setattr__(self, "roles", roles)
        if self.quality is not None and np.shape(self.quality) != pos.shape[:2]:
            raise ValueError(f"quality must have shape {pos.shape[:2]}")

    # -- shape ---------------------------------------------------------------
    @property
    def n_frames(self) -> int:
        return self.positions.shape[0]

    @property
    def n_agents(self) -> int:
        return self.positions.shape[1]

    @property
    def dt(self) -> float:
        return 1.0 / self.fps

    @property
    def duration(self) -> float:
        return self.n_frames / self.fps

    @property
    def robot_indices(self) -> list[int]:
        return [i for i, r in enumerate(self.roles) if r == ROBOT]

    @property
    def fish_indices(self) -> list[int]:
        return [i for i, r in enumerate(self.roles) if r == FISH]

    @property
    def name(self) -> str:
        return str(self.provenance.get("name", self.provenance.get("source", "trajectory")))

    # -- derived (cached; arrays are shared, treat them as read-only) ---------
    def require_identities(self, what: str) -> None:
        if not self.identities:
            raise ValueError(f"{self.name}: {what} needs individual identities, which this "
                             "data set does not keep (columns are not the same fish over time)")

    @cached_property
    def velocity(self) -> np.ndarray:
        self.require_identities("velocity")
        return central_difference(self.positions, self.dt)

    @cached_property
    def speed(self) -> np.ndarray:
        v = self.velocity
        return np.hypot(v[..., 0], v[..., 1])

    @cached_property
    def heading(self) -> np.ndarray:
        v = self.velocity
        h = np.arctan2(v[..., 1], v[..., 0])
        return np.where(self.speed >= MIN_HEADING_SPEED, h, np.nan)

    @cached_property
    def angular_speed(self) -> np.ndarray:
        h = self.heading
        w = np.full_like(h, np.nan)
        if len(h) >= 3:
            w[1:-1] = wrap_angle(h[2:] - h[:-2]) / (2 * self.dt)
        if len(h) >= 2:
            w[0] = wrap_angle(h[1] - h[0]) / self.dt
            w[-1] = wrap_angle(h[-1] - h[-2]) / self.dt
        return w

    @cached_property
    def wall_distance(self) -> np.ndarray:
        if self.arena is None:
            raise ValueError(f"{self.name}: no arena set; pass arena= or fit one")
        return self.arena.wall_distance(self.positions)

    # -- new trajectories ------------------------------------------------------
    def fill_gaps(self, max_gap: int) -> Trajectory:
        """A copy with NaN runs of at most ``max_gap`` frames interpolated."""
        if not self.identities:
            return self
        return replace(self, positions=interpolate_gaps(self.positions, max_gap),
                       provenance={**self.provenance, "max_gap": int(max_gap)})

    def frames(self, start: int, stop: int | None = None) -> Trajectory:
        """A copy holding frames ``start:stop``."""
        q = None if self.quality is None else self.quality[start:stop]
        return replace(self, positions=self.positions[start:stop], quality=q)

    def agents(self, idx: list[int]) -> Trajectory:
        """A copy holding only the agents ``idx`` (in that order)."""
        q = None if self.quality is None else self.quality[:, idx]
        return replace(self, positions=self.positions[:, idx], quality=q,
                       roles=tuple(self.roles[i] for i in idx))

    def fish_only(self) -> Trajectory:
        """The trajectory without its robot agents (itself when it has none)."""
        return self.agents(self.fish_indices) if self.robot_indices else self

    def with_roles(self, roles: tuple[str, ...] | list[str]) -> Trajectory:
        return replace(self, roles=tuple(roles))

    def with_arena(self, arena: Arena) -> Trajectory:
        return replace(self, arena=arena)

    def __repr__(self) -> str:
        arena = getattr(self.arena, "name", None)
        return (f"Trajectory({self.name!r}, T={self.n_frames}, N={self.n_agents}, "
                f"fps={self.fps:g}, arena={arena}, robots={self.robot_indices})")
