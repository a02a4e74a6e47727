"""Fish-shaped meshes made with trimesh: the 7.5 cm lure and the replayed zebrafish.

A streamlined body (an icosphere stretched along x and tapered towards the tail) and a
forked caudal fin (the convex hull of a thin fan), pointing along +x, centred on the
body's centre of mass, exported as binary STL for MuJoCo.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import trimesh


def fish_mesh(length: float, width_ratio: float = 0.17, height_ratio: float = 0.22
              ) -> trimesh.Trimesh:
    """A fish of total ``length`` (m) pointing along +x."""
    body_len = 0.78 * length
    body = trimesh.creation.icosphere(subdivisions=3)
    v = body.vertices.copy()
    taper = np.clip(1.0 + 0.55 * v[:, 0], 0.25, 1.0)  # thinner towards the tail (x < 0)
    v[:, 0] *= body_len / 2
    v[:, 1] *= length * width_ratio / 2 * np.where(v[:, 0] < 0, taper, 1.0)
    v[:, 2] *= length * height_ratio / 2 * np.where(v[:, 0] < 0, taper, 1.0)
    body = trimesh.Trimesh(v, body.faces)
    x0 = -body_len / 2 + 0.02 * length
    span = 0.16 * length
    fin_pts = np.array([[x0, 0, -0.01 * length], [x0, 0, 0.01 * length],
                        [x0 - 0.24 * length, span / 2, 0.004 * length],
                        [x0 - 0.24 * length, -span / 2, 0.004 * length],
                        [x0 - 0.24 * length, span / 2, -0.004 * length],
                        [x0 - 0.24 * length, -span / 2, -0.004 * length]])
    fin = trimesh.convex.convex_hull(fin_pts)
    mesh = trimesh.util.concatenate([body, fin])
    mesh.apply_translation([0.11 * length, 0.0, 0.0])  # centre the whole fish on x = 0
    return mesh


@lru_cache(maxsize=8)
def fish_stl(length: float) -> bytes:
    """Binary STL of ``fish_mesh(length)``."""
    return fish_mesh(length).export(file_type="stl")
