"""Arena geometry as scalar numba functions, for the fused simulation kernels.

An arena is passed to kernels as ``(kind, params)``: kind 0 is a square with
params ``(x0, y0, x1, y1)``, kind 1 a ring with params ``(cx, cy, r_inner, r_outer)``.
They mirror ``lure.arena`` exactly (tests check it).
"""

from __future__ import annotations

import math

import numpy as np

from .arena import RingArena, SquareArena
from .jit import kernel

SQUARE, RING = 0, 1


def arena_code(arena: SquareArena | RingArena) -> tuple[int, np.ndarray]:
    """(kind, params) for an arena object."""
    if isinstance(arena, SquareArena):
        return SQUARE, np.array(arena.bounds, dtype=np.float64)
    if isinstance(arena, RingArena):
        return RING, np.array([*arena.centre, arena.r_inner, arena.r_outer], dtype=np.float64)
    raise TypeError(f"unsupported arena {arena!r}")


@kernel(inline=True)
def nearest_wall(x: float, y: float, kind: int, p: np.ndarray) -> tuple[float, float, float]:
    """Signed distance to the nearest wall and the unit vector towards it."""
    if kind == SQUARE:
        d, nx, ny = x - p[0], -1.0, 0.0
        if p[2] - x < d:
            d, nx, ny = p[2] - x, 1.0, 0.0
        if y - p[1] < d:
            d, nx, ny = y - p[1], 0.0, -1.0
        if p[3] - y < d:
            d, nx, ny = p[3] - y, 0.0, 1.0
        return d, nx, ny
    dx, dy = x - p[0], y - p[1]
    r = math.hypot(dx, dy)
    if r < 1e-12:
        ux, uy = 1.0, 0.0
    else:
        ux, uy = dx / r, dy / r
    if p[3] - r <= r - p[2]:
        return p[3] - r, ux, uy
    return r - p[2], -ux, -uy


@kernel(inline=True)
def clamp_inside(x: float, y: float, kind: int, p: np.ndarray, margin: float
                 ) -> tuple[float, float]:
    """The nearest point at least ``margin`` from every wall."""
    if kind == SQUARE:
        return (min(max(x, p[0] + margin), p[2] - margin),
                min(max(y, p[1] + margin), p[3] - margin))
    dx, dy = x - p[0], y - p[1]
    r = math.hypot(dx, dy)
    rc = min(max(r, p[2] + margin), p[3] - margin)
    if r < 1e-12:
        return p[0] + rc, p[1]
    return p[0] + dx * rc / r, p[1] + dy * rc / r
