"""The paper's controller inputs for a focal agent, and their normalisation.

For each other agent (sorted nearest first) five numbers: the direction towards it
relative to the focal heading as ``(cos a, sin a)``, its distance divided by the arena
diameter, and the heading difference as ``(cos d, sin d)``. Then the nearest wall:
``(cos b, sin b)`` of its direction relative to the heading and its distance divided by
the arena's half width. Then the focal agent's linear speed at t and t-1 divided by
``v_max`` and its angular speed at t and t-1 divided by ``w_max``. Angles enter as
cosine and sine, so there is no jump at +-pi.

An agent whose position is unknown at a frame is encoded as far away: distance 1 and
zero direction vectors (sorted last); an unknown heading gives a zero alignment vector.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .geometry import nearest_wall
from .jit import kernel

PER_AGENT = 5
OWN = 7  # wall (3) + speeds (4)


def n_inputs(n_others: int) -> int:
    return PER_AGENT * n_others + OWN


@dataclass(frozen=True)
class Normalisation:
    """Scales dividing distances and speeds; saved with every controller."""

    distance: float  # m, arena diameter
    wall: float  # m, arena half width
    speed: float  # m/s
    angular_speed: float  # rad/s

    def array(self) -> np.ndarray:
        return np.array([self.distance, self.wall, self.speed, self.angular_speed])

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


@kernel(inline=True)
def perceive(px: float, py: float, c: float, s: float, v: float, v_prev: float, w: float,
             w_prev: float, oxy: np.ndarray, ocs: np.ndarray, kind: int, ap: np.ndarray,
             norm: np.ndarray, out: np.ndarray, dist: np.ndarray, order: np.ndarray) -> None:
    """Fill ``out`` with the inputs of one focal agent at (px, py) heading (c, s) = (cos,
    sin); the others at ``oxy`` (M, 2) with headings ``ocs`` (M, 2) = (cos, sin) (NaN if
    unknown)."""
    m = oxy.shape[0]
    inv_dist, inv_wall = 1.0 / norm[0], 1.0 / norm[1]
    for j in range(m):
        dx, dy = oxy[j, 0] - px, oxy[j, 1] - py
        d = math.sqrt(dx * dx + dy * dy)
        dist[j] = d if d == d else 1e30
    # insertion sort of at most a handful of neighbours
    for j in range(m):
        order[j] = j
    for a in range(1, m):
        key = order[a]
        b = a - 1
        while b >= 0 and dist[order[b]] > dist[key]:
            order[b + 1] = order[b]
            b -= 1
        order[b + 1] = key
    k = 0
    for q in range(m):
        j = order[q]
        if dist[j] >= 1e30:
            out[k] = 0.0
            out[k + 1] = 0.0
            out[k + 2] = 1.0
            out[k + 3] = 0.0
            out[k + 4] = 0.0
        else:
            dx, dy = oxy[j, 0] - px, oxy[j, 1] - py
            d = dist[j]
            if d > 1e-12:
                inv = 1.0 / d
                ex, ey = dx * inv, dy * inv
                out[k] = ex * c + ey * s
                out[k + 1] = ey * c - ex * s
            else:
                out[k] = 0.0
                out[k + 1] = 0.0
            out[k + 2] = d * inv_dist
            hc, hs = ocs[j, 0], ocs[j, 1]
            if hc == hc:
                out[k + 3] = hc * c + hs * s
                out[k + 4] = hs * c - hc * s
            else:
                out[k + 3] = 0.0
                out[k + 4] = 0.0
        k += PER_AGENT
    dw, nx, ny = nearest_wall(px, py, kind, ap)
    out[k] = nx * c + ny * s
    out[k + 1] = ny * c - nx * s
    inv_v, inv_w = 1.0 / norm[2], 1.0 / norm[3]
    out[k + 2] = dw * inv_wall
    out[k + 3] = v * inv_v
    out[k + 4] = v_prev * inv_v
    out[k + 5] = w * inv_w
    out[k + 6] = w_prev * inv_w


@kernel()
def perceive_batch(state: np.ndarray, oxy: np.ndarray, ocs: np.ndarray, kind: int,
                   ap: np.ndarray, norm: np.ndarray, out: np.ndarray) -> None:
    """Inputs for P focal agents at once (serial: P small steps, called once per frame).

    ``state`` (P, 7): x, y, heading, v, v_prev, w, w_prev; ``oxy`` (P, M, 2) and
    ``ocs`` (P, M, 2) the other agents seen by each; ``out`` (P, n_inputs).
    """
    p_count, m = oxy.shape[0], oxy.shape[1]
    for i in range(p_count):
        dist = np.empty(m)
        order = np.empty(m, dtype=np.int64)
        st = state[i]
        perceive(st[0], st[1], math.cos(st[2]), math.sin(st[2]), st[3], st[4], st[5], st[6],
                 oxy[i], ocs[i], kind, ap, norm, out[i], dist, order)


def heading_vectors(heading: np.ndarray) -> np.ndarray:
    """(cos, sin) of headings (..., ) as (..., 2), NaN where the heading is unknown."""
    return np.ascontiguousarray(np.stack([np.cos(heading), np.sin(heading)], axis=-1))
