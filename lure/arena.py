"""Arenas: the paper's square tank and the papaspyros2019 ring corridor.

Every geometric query is vectorised over arbitrary leading dimensions of an
``(..., 2)`` array of positions in metres. ``wall_distance`` is *signed*: positive
inside, negative for points outside the swimmable area (tracking errors), which the
feature histograms then clip into their first bin.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

TANK_SIZE = 1.0  # m, the paper's 1000 x 1000 mm aquarium
TANK_DEPTH = 0.1  # m


class Arena(Protocol):
    """What every arena offers."""

    name: str

    def wall_distance(self, xy: np.ndarray) -> np.ndarray: ...
    def wall_direction(self, xy: np.ndarray) -> np.ndarray: ...
    def contains(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray: ...
    def clamp(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray: ...
    def to_dict(self) -> dict[str, Any]: ...

    @property
    def max_wall_distance(self) -> float: ...
    @property
    def max_distance(self) -> float: ...
    @property
    def bounds(self) -> tuple[float, float, float, float]: ...


@dataclass(frozen=True)
class SquareArena:
    """Axis-aligned square tank with its lower-left corner at ``origin``."""

    size: float = TANK_SIZE
    origin: tuple[float, float] = (0.0, 0.0)
    name: str = "square"

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        x0, y0 = self.origin
        return (x0, y0, x0 + self.size, y0 + self.size)

    @property
    def centre(self) -> tuple[float, float]:
        return (self.origin[0] + self.size / 2, self.origin[1] + self.size / 2)

    @property
    def max_wall_distance(self) -> float:
        return self.size / 2

    @property
    def max_distance(self) -> float:
        return float(np.sqrt(2.0) * self.size)

    def _gaps(self, xy: np.ndarray) -> np.ndarray:
        """Distances to the (left, right, bottom, top) walls, shape (..., 4)."""
        xy = np.asarray(xy, dtype=float)
        x0, y0, x1, y1 = self.bounds
        return np.stack([xy[..., 0] - x0, x1 - xy[..., 0], xy[..., 1] - y0, y1 - xy[..., 1]], -1)

    def wall_distance(self, xy: np.ndarray) -> np.ndarray:
        return self._gaps(xy).min(axis=-1)

    def wall_direction(self, xy: np.ndarray) -> np.ndarray:
        """Unit vector from each point towards its nearest wall."""
        normals = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]])
        return normals[self._gaps(xy).argmin(axis=-1)]

    def contains(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray:
        return self.wall_distance(xy) >= margin

    def clamp(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray:
        x0, y0, x1, y1 = self.bounds
        lo, hi = np.array([x0 + margin, y0 + margin]), np.array([x1 - margin, y1 - margin])
        return np.clip(xy, lo, hi)

    def to_dict(self) -> dict[str, Any]:
        return {"type": "square", "size": self.size, "origin": list(self.origin)}


@dataclass(frozen=True)
class RingArena:
    """Annular corridor between two concentric circular walls."""

    centre: tuple[float, float]
    r_inner: float
    r_outer: float
    name: str = "ring"

    def __post_init__(self) -> None:
        if not 0 <= self.r_inner < self.r_outer:
            raise ValueError(f"ring radii must satisfy 0 <= r_inner < r_outer, got "
                             f"{self.r_inner}, {self.r_outer}")

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        cx, cy = self.centre
        r = self.r_outer
        return (cx - r, cy - r, cx + r, cy + r)

    @property
    def max_wall_distance(self) -> float:
        return (self.r_outer - self.r_inner) / 2

    @property
    def max_distance(self) -> float:
        return 2 * self.r_outer

    def _polar(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Offset from the centre, radius and outward unit vector ((1, 0) at the centre)."""
        d = np.asarray(xy, dtype=float) - np.asarray(self.centre)
        r = np.hypot(d[..., 0], d[..., 1])
        at_centre = r < 1e-12
        radial = np.where(at_centre[..., None], np.array([1.0, 0.0]),
                          d / np.where(at_centre, 1.0, r)[..., None])
        return d, r, radial

    def wall_distance(self, xy: np.ndarray) -> np.ndarray:
        _, r, _ = self._polar(xy)
        return np.minimum(r - self.r_inner, self.r_outer - r)

    def wall_direction(self, xy: np.ndarray) -> np.ndarray:
        """Unit vector from each point towards its nearest wall (radial)."""
        _, r, radial = self._polar(xy)
        outer = (self.r_outer - r) <= (r - self.r_inner)
        return np.where(outer[..., None], radial, -radial)

    def contains(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray:
        return self.wall_distance(xy) >= margin

    def clamp(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray:
        _, r, radial = self._polar(xy)
        r_c = np.clip(r, self.r_inner + margin, self.r_outer - margin)
        return np.asarray(self.centre) + radial * r_c[..., None]

    def to_dict(self) -> dict[str, Any]:
        return {"type": "ring", "centre": list(self.centre), "r_inner": self.r_inner,
                "r_outer": self.r_outer}


def arena_from_dict(d: dict[str, Any]) -> SquareArena | RingArena:
    """Inverse of ``to_dict`` for both arena types."""
    kind = d.get("type")
    if kind == "square":
        return SquareArena(size=float(d["size"]), origin=tuple(d.get("origin", (0.0, 0.0))))
    if kind == "ring":
        return RingArena(centre=tuple(d["centre"]), r_inner=float(d["r_inner"]),
                         r_outer=float(d["r_outer"]))
    raise ValueError(f"unknown arena type {kind!r} (expected 'square' or 'ring')")


def _finite_points(positions: np.ndarray) -> np.ndarray:
    pts = np.asarray(positions, dtype=float).reshape(-1, 2)
    pts = pts[np.isfinite(pts).all(axis=1)]
    if len(pts) < 10:
        raise ValueError("need at least 10 finite positions to fit an arena")
    return pts


def fit_ring(positions: np.ndarray, quantile: float = 0.005,
             body_margin: float = 0.005) -> RingArena:
    """Fit a ring corridor to tracked positions (any shape ending in 2, metres).

    The centre is the algebraic (Kasa) least-squares circle fit of all points, which
    is unbiased for points filling an annulus. The radii are the ``quantile`` and
    ``1 - quantile`` quantiles of the radial distances (robust to the few spurious
    detections across the inner disc), widened by ``body_margin`` because a tracked
    centroid stays about half a body width away from a wall.
    """
    pts = _finite_points(positions)
    a = np.column_stack([2 * pts, np.ones(len(pts))])
    b = (pts ** 2).sum(axis=1)
    (cx, cy, _), *_ = np.linalg.lstsq(a, b, rcond=None)
    r = np.hypot(pts[:, 0] - cx, pts[:, 1] - cy)
    r_in, r_out = np.quantile(r, [quantile, 1 - quantile])
    return RingArena(centre=(float(cx), float(cy)), r_inner=float(max(r_in - body_margin, 0.0)),
                     r_outer=float(r_out + body_margin))


def fit_square(positions: np.ndarray, quantile: float = 0.001,
               body_margin: float = 0.005) -> SquareArena:
    """Fit an axis-aligned square tank to tracked positions (robust bounding box)."""
    pts = _finite_points(positions)
    lo = np.quantile(pts, quantile, axis=0) - body_margin
    hi = np.quantile(pts, 1 - quantile, axis=0) + body_margin
    size = float((hi - lo).max())
    centre = (lo + hi) / 2
    return SquareArena(size=size, origin=(float(centre[0] - size / 2), float(centre[1] - size / 2)))


def fit_arena(positions: np.ndarray) -> SquareArena | RingArena:
    """Fit a ring corridor if the data leave a central disc empty, else a square tank.

    A corridor is recognised when fewer than 0.5 % of the points lie within half the
    fitted inner radius of the fitted centre.
    """
    pts = _finite_points(positions)
    ring = fit_ring(pts)
    r = np.hypot(pts[:, 0] - ring.centre[0], pts[:, 1] - ring.centre[1])
    if ring.r_inner > 0.05 and np.mean(r < 0.5 * ring.r_inner) < 0.005:
        return ring
    return fit_square(pts)
