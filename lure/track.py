"""Camera-based tracking of the agents in an overhead video, with OpenCV.

Each frame is compared with the background (the known white tank, or the per-pixel
median of frames sampled over the video): neutral dark pixels are fish, orange pixels
the lure (with the dark pixels touching it, its eye). Connected components give blobs
and their darkness-weighted centroids; identities are kept by an optimal assignment
(``scipy.optimize.linear_sum_assignment``) of blobs to the positions predicted from each
agent's last two sightings. A blob much larger than a single fish holds several fish
that overlap: the agents assigned to it, and any agent left without a blob, get NaN for
that frame (never a guessed position) and are predicted on until seen again.

Pixels become metres through ``Camera``, the overhead camera's model: perspective from
``height`` above the floor's centre, the floor (z = 0) exactly filling the square image,
so a point at height z is seen at the floor point scaled by 1 / (1 - z / height) about
the centre. Each agent is back-projected at the height it swims at.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from scipy.optimize import linear_sum_assignment

from .arena import Arena
from .trajectory import FISH, ROBOT, Trajectory

FISH_HEIGHT = 0.02  # m, the replayed fish's mocap height (lure.physics.physics.fish_mocap)
LURE_HEIGHT = 0.012  # m, PhysicsParams.lure_height
DARK = 40  # grey levels below the background that make a pixel foreground
NEUTRAL = 40  # max - min of the channels below which a pixel is grey (a fish), not an overlay
ORANGE = 90  # red - blue above which a pixel belongs to the lure
STAMP_BOX = (0, 0, 74, 18)  # x0, y0, x1, y1 (px): where lure.render draws the time stamp
_KERNEL3, _KERNEL5 = np.ones((3, 3), np.uint8), np.ones((5, 5), np.uint8)
Box = tuple[int, int, int, int]


@dataclass(frozen=True)
class Camera:
    """The overhead camera: ``height`` m above the centre of a ``tank`` m square floor that
    exactly fills its ``pixels`` x ``pixels`` image. Pixel coordinates are OpenCV's:
    (column, row), the centre of pixel (i, j) at (i, j), row 0 at the tank's +y side."""

    tank: float = 1.0
    height: float = 1.0
    pixels: int = 500

    def to_pixels(self, xy: np.ndarray, z: float | np.ndarray = 0.0) -> np.ndarray:
        """Pixel coordinates (..., 2) of points ``xy`` (..., 2) at height ``z`` (m)."""
        c, half = self.tank / 2, self.pixels / 2
        k = half / (c * (1.0 - np.asarray(z, float) / self.height))
        xy = np.asarray(xy, float)
        return np.stack([half + (xy[..., 0] - c) * k - 0.5,
                         half - (xy[..., 1] - c) * k - 0.5], axis=-1)

    def to_world(self, uv: np.ndarray, z: float | np.ndarray = 0.0) -> np.ndarray:
        """Inverse of ``to_pixels``: world x, y (..., 2) of pixel coordinates at height z."""
        c, half = self.tank / 2, self.pixels / 2
        k = c * (1.0 - np.asarray(z, float) / self.height) / half
        uv = np.asarray(uv, float)
        return np.stack([c + (uv[..., 0] + 0.5 - half) * k,
                         c - (uv[..., 1] + 0.5 - half) * k], axis=-1)


def video_frames(path: str | Path) -> tuple[Iterator[np.ndarray], int, float]:
    """RGB frames of a video file, its frame count and its frame rate."""
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise ValueError(f"{path}: cannot open the video")
    n, fps = int(cap.get(cv2.CAP_PROP_FRAME_COUNT)), float(cap.get(cv2.CAP_PROP_FPS))

    def frames() -> Iterator[np.ndarray]:
        try:
            while True:
                ok, bgr = cap.read()
                if not ok:
                    return
                yield cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        finally:
            cap.release()
    return frames(), n, fps


def median_background(path_or_frames: str | Path | np.ndarray, samples: int = 50) -> np.ndarray:
    """Per-pixel median grey level of ``samples`` frames spread over the video."""
    if isinstance(path_or_frames, np.ndarray):
        frames = path_or_frames
        pick = frames[np.linspace(0, len(frames) - 1, min(samples, len(frames))).astype(int)]
    else:
        it, n, _ = video_frames(path_or_frames)
        keep = set(np.linspace(0, max(n - 1, 0), samples).astype(int).tolist())
        pick = np.array([f for i, f in enumerate(it) if i in keep])
    grey = [cv2.cvtColor(f, cv2.COLOR_RGB2GRAY) for f in pick]
    return np.median(np.array(grey), axis=0).astype(np.float32)


def _blobs(mask: np.ndarray, weight: np.ndarray, min_area: float, ignore: Sequence[Box]
           ) -> np.ndarray:
    """Weighted centroids (u, v) and weighted areas (px) of ``mask``'s components, but
    those touching a box of ``ignore``."""
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    out = []
    for k in range(1, n):
        x, y, w, h, _ = stats[k]
        if any(x <= x1 and x + w >= x0 and y <= y1 and y + h >= y0 for x0, y0, x1, y1 in ignore):
            continue
        sub = weight[y:y + h, x:x + w] * (labels[y:y + h, x:x + w] == k)
        m = cv2.moments(sub)
        area = m["m00"] / 255.0
        if area >= min_area:
            out.append((x + m["m10"] / m["m00"], y + m["m01"] / m["m00"], area))
    return np.array(out, float).reshape(-1, 3)


def detect(frame: np.ndarray, background: np.ndarray | float = 255.0, min_area: float = 4.0,
           ignore: Sequence[Box] = (STAMP_BOX,)) -> tuple[np.ndarray, np.ndarray]:
    """Blobs of an RGB frame: fish (K, 3) and lures (L, 3) as pixel u, v and area (px).

    Fish pixels are grey and darker than the background by more than DARK; lure pixels
    orange, plus the dark pixels next to them (the eye). Fish blobs are the components of
    the fish pixels dilated by one pixel (a thin tail joins its body); centroids are
    weighted by darkness (anti-aliased edges count in part). Blobs touching a box of
    ``ignore`` (the time stamp) are left out: they may be cut.
    """
    r, g, b = cv2.split(frame)
    grey = cv2.cvtColor(frame, cv2.COLOR_RGB2GRAY)
    if np.isscalar(background):
        dark = cv2.subtract(np.full_like(grey, int(background)), grey)
    else:
        dark = cv2.subtract(np.asarray(background, np.uint8), grey)
    chroma = cv2.subtract(cv2.max(cv2.max(r, g), b), cv2.min(cv2.min(r, g), b))
    redness = cv2.subtract(r, b)
    orange = (redness > ORANGE).view(np.uint8)
    fish = ((dark > DARK) & (chroma < NEUTRAL)).view(np.uint8) & ~orange & 1
    near = cv2.dilate(orange, _KERNEL5)
    lure = orange | (fish & near)  # the lure's dark eye belongs to the lure
    fish &= 1 - near
    fish_w = cv2.multiply(dark, fish, dtype=cv2.CV_32F)
    lure_w = cv2.multiply(cv2.max(dark, redness), lure, dtype=cv2.CV_32F)
    return (_blobs(cv2.dilate(fish, _KERNEL3), fish_w, min_area, ignore),
            _blobs(lure, lure_w, min_area, ignore))


class _Identities:
    """Nearest assignment of blobs to predicted agent positions, over frames (pixels)."""

    def __init__(self, n: int, gate: float, merge_ratio: float,
                 initial: np.ndarray | None = None):
        self.last = np.full((n, 2), np.nan) if initial is None else np.array(initial, float)
        self.vel = np.zeros((n, 2))
        self.seen = np.where(np.isfinite(self.last).all(axis=1), 0, -1)
        self.gate, self.merge_ratio = gate, merge_ratio
        self.areas: list[float] = []
        self.merged = 0

    def step(self, t: int, blobs: np.ndarray) -> np.ndarray:
        n = len(self.last)
        out = np.full((n, 2), np.nan)
        if n == 0 or len(blobs) == 0:
            return out
        gap = np.maximum(t - self.seen, 1)
        known = self.seen >= 0
        pred = self.last + self.vel * gap[:, None]
        if len(blobs) == n:
            self.areas.append(float(np.median(blobs[:, 2])))
        ref = float(np.median(self.areas[-200:])) if self.areas else np.inf
        merged = blobs[:, 2] > self.merge_ratio * ref
        cost = np.hypot(*(pred[:, None] - blobs[None, :, :2]).transpose(2, 0, 1))
        cost = np.where(known[:, None], cost, 1e6)  # new agents take what is left over
        rows, cols = linear_sum_assignment(cost)
        for i, j in zip(rows, cols, strict=True):
            if known[i] and cost[i, j] > self.gate * gap[i]:
                continue
            if merged[j]:
                self.merged += 1
                continue
            if known[i]:
                self.vel[i] = (blobs[j, :2] - self.last[i]) / gap[i]
            self.last[i], self.seen[i] = blobs[j, :2], t
            out[i] = blobs[j, :2]
        return out


def track(source: str | Path | np.ndarray, roles: Sequence[str], *, fps: float | None = None,
          heights: Sequence[float] | None = None, background: str | np.ndarray = "white",
          camera: Camera | None = None, initial: np.ndarray | None = None,
          arena: Arena | None = None, max_jump: float = 0.05, merge_ratio: float = 1.5,
          min_area: float = 4.0, ignore: Sequence[Box] = (STAMP_BOX,)) -> Trajectory:
    """Track the agents of a video (a file, or RGB frames (T, H, W, 3)) into a Trajectory.

    ``roles`` names each agent ('fish' or 'robot', the orange lure). ``heights`` (m) are
    the heights they swim at (default: fish FISH_HEIGHT, robots LURE_HEIGHT).
    ``background`` is 'white' (the known tank), 'median' (estimated from the video) or a
    grey image. ``initial`` (N, 2) world positions fix the identities at the first frame;
    without it agents take the first blobs seen. ``max_jump`` (m per frame) gates the
    assignment; a blob above ``merge_ratio`` times the usual fish area counts as merged.
    Blobs touching a box of ``ignore`` (pixels x0, y0, x1, y1; the time stamp) are not used.
    Videos with trails drawn are not meant for tracking.
    """
    roles = tuple(roles)
    camera = camera or Camera()
    if heights is None:
        heights = [LURE_HEIGHT if r == ROBOT else FISH_HEIGHT for r in roles]
    z = np.asarray(heights, float)
    if isinstance(source, np.ndarray):
        frames, n_frames, fps = iter(source), len(source), fps or 15.0
        name = "frames"
    else:
        frames, n_frames, vfps = video_frames(source)
        fps, name = fps or vfps, Path(source).name
    if isinstance(background, str):
        if background not in ("white", "median"):
            raise ValueError(f"background must be 'white', 'median' or an image; got "
                             f"{background!r}")
        bg = 255.0 if background == "white" else median_background(source)
    else:
        bg = np.asarray(background, np.float32)
    groups = {role: [i for i, r in enumerate(roles) if r == role] for role in (FISH, ROBOT)}
    px_per_m = camera.pixels / camera.tank
    ids = {}
    for role, idx in groups.items():
        init = None
        if initial is not None:
            init = camera.to_pixels(np.asarray(initial, float)[idx], z[idx])
        ids[role] = _Identities(len(idx), max_jump * px_per_m, merge_ratio if role == FISH
                                else np.inf, init)
    out = []
    for t, frame in enumerate(frames):
        blobs = dict(zip((FISH, ROBOT), detect(frame, bg, min_area, ignore), strict=True))
        uv = np.full((len(roles), 2), np.nan)
        for role, idx in groups.items():
            if idx:
                uv[idx] = ids[role].step(t, blobs[role])
        out.append(camera.to_world(uv, z))
    positions = np.array(out).reshape(len(out), len(roles), 2)
    if len(positions) != n_frames and not isinstance(source, np.ndarray):
        n_frames = len(positions)  # containers may round the frame count
    return Trajectory(positions, float(fps), arena, roles,
                      provenance={"source": name, "tracker": "lure.track",
                                  "merged_blobs": ids[FISH].merged, "frames": n_frames})


def match_error(tracked: np.ndarray, truth: np.ndarray) -> tuple[float, float, np.ndarray]:
    """RMS error (m) of tracked positions (T, N, 2) against ``truth``, after matching the
    identities once over the whole clip; the fraction of positions tracked; the order."""
    d = np.hypot(*(tracked[:, :, None] - truth[:, None, :]).transpose(3, 0, 1, 2))  # T,N,N
    cost = np.nanmean(np.where(np.isfinite(d), d, np.nan), axis=0)
    cost = np.where(np.isfinite(cost), cost, 1e6)
    _, order = linear_sum_assignment(cost)
    inv = np.argsort(order)
    t = tracked[:, inv]
    err = np.hypot(*(t - truth).transpose(2, 0, 1))
    ok = np.isfinite(err)
    return float(np.sqrt(np.mean(err[ok] ** 2))), float(ok.mean()), inv
