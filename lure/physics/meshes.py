"""Fish-shaped meshes made with trimesh: the 7.5 cm lure and the replayed zebrafish.

A streamlined body (an icosphere stretched along x and tapered towards the tail) and a
forked caudal fin (the convex hull of a thin fan), pointing along +x, exported as binary
STL for MuJoCo. The origin is the centroid of the fish's top-view silhouette (its
projection on the xy plane, area-weighted), so the centroid of a blob an overhead camera
sees is the body's position (``lure.track``).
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
    cx, cy = silhouette_centroid(mesh)
    mesh.apply_translation([-cx, -cy, 0.0])  # the top view's centroid on the origin
    return mesh


def silhouette_centroid(mesh: trimesh.Trimesh, rows: int = 400, cols: int = 2000
                        ) -> tuple[float, float]:
    """Area-weighted centroid (x, y) of the mesh's projection on the xy plane.

    The silhouette is the union of the projected triangles, rasterised by scanlines: each
    triangle covers an x interval on each row, and a difference array marks the union.
    """
    tri = mesh.vertices[mesh.faces][:, :, :2]  # (F, 3, 2)
    lo, hi = mesh.vertices[:, :2].min(axis=0), mesh.vertices[:, :2].max(axis=0)
    hx, hy = (hi[0] - lo[0]) / cols, (hi[1] - lo[1]) / rows
    ys = lo[1] + hy * (np.arange(rows) + 0.5)
    a, b = tri, np.roll(tri, -1, axis=1)  # the three edges a -> b
    ya, yb = a[:, :, 1, None], b[:, :, 1, None]  # (F, 3, 1)
    crosses = (np.minimum(ya, yb) <= ys) & (ys < np.maximum(ya, yb))  # (F, 3, R)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (ys - ya) / (yb - ya)
        x = a[:, :, 0, None] + s * (b[:, :, 0, None] - a[:, :, 0, None])
    x = np.where(crosses, x, np.nan)
    ok = crosses.sum(axis=1) >= 2  # (F, R)
    f_idx, r_idx = np.nonzero(ok)
    xl = np.nanmin(x[f_idx, :, r_idx], axis=1)
    xr = np.nanmax(x[f_idx, :, r_idx], axis=1)
    i0 = np.clip(np.ceil((xl - lo[0]) / hx - 0.5), 0, cols).astype(int)
    i1 = np.clip(np.floor((xr - lo[0]) / hx - 0.5) + 1, 0, cols).astype(int)
    diff = np.zeros((rows, cols + 1), np.int32)
    np.add.at(diff, (r_idx, i0), 1)
    np.add.at(diff, (r_idx, i1), -1)
    cover = np.cumsum(diff[:, :cols], axis=1) > 0
    r, c = np.nonzero(cover)
    return float(lo[0] + hx * (c.mean() + 0.5)), float(ys[r].mean())


@lru_cache(maxsize=8)
def fish_stl(length: float) -> bytes:
    """Binary STL of ``fish_mesh(length)``."""
    return fish_mesh(length).export(file_type="stl")
