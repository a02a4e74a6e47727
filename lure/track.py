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
EYE = 10.0  # px, dark blobs smaller than this on the lure's edge are its eye
FISH_LENGTH, LURE_LENGTH = 0.035, 0.075  # m (lure.physics.model.FISH_LENGTH, PhysicsParams)
SILHOUETTE = 0.111  # top-view area / length^2 of lure.physics.meshes.fish_mesh
PREDICT = 3  # frames at most of constant-velocity prediction for an agent not seen
FRAGMENT = 0.35  # blobs smaller than this times an agent's area are not assigned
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
        grey = [cv2.cvtColor(f, cv2.COLOR_RGB2GRAY) for f in pick]
    else:
        cap = cv2.VideoCapture(str(path_or_frames))
        n, grey = int(cap.get(cv2.CAP_PROP_FRAME_COUNT)), []
        for i in np.unique(np.linspace(0, max(n - 1, 0), samples).astype(int)):
            cap.set(cv2.CAP_PROP_POS_FRAMES, int(i))  # seek: no decoding of the whole video
            ok, bgr = cap.read()
            if ok:
                grey.append(cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY))
        cap.release()
        if not grey:
            raise ValueError(f"{path_or_frames}: no frames to estimate the background from")
    return np.median(np.array(grey), axis=0).astype(np.float32)


@dataclass
class Blobs:
    """Blobs of one class in a frame: (K, 3) pixel u, v, weighted area, and each one's
    pixels (P, 2) u, v with their weights (P,)."""

    stats: np.ndarray
    pixels: list[tuple[np.ndarray, np.ndarray]]


def _blobs(mask: np.ndarray, weight: np.ndarray, min_area: float, ignore: Sequence[Box]
           ) -> Blobs:
    """Weighted centroids and areas of ``mask``'s components, but those touching a box of
    ``ignore``."""
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    out, pixels = [], []
    for k in range(1, n):
        x, y, w, h, _ = stats[k]
        if any(x <= x1 and x + w >= x0 and y <= y1 and y + h >= y0 for x0, y0, x1, y1 in ignore):
            continue
        sub = weight[y:y + h, x:x + w] * (labels[y:y + h, x:x + w] == k)
        total = float(sub.sum())
        if total / 255.0 < min_area:
            continue
        v, u = np.nonzero(sub)
        wk = sub[v, u].astype(float)
        pts = np.column_stack([u + x, v + y]).astype(float)
        out.append((*(wk @ pts / total), total / 255.0))
        pixels.append((pts, wk))
    return Blobs(np.array(out, float).reshape(-1, 3), pixels)


def _join_fragments(blobs: Blobs, fragment: float, reach: float) -> Blobs:
    """Blobs smaller than ``fragment`` times the largest (a tail fin cut off by a sub-pixel
    stalk) joined to the nearest larger blob within ``reach`` px."""
    st = blobs.stats
    if len(st) < 2:
        return blobs
    small = st[:, 2] < fragment * st[:, 2].max()
    big = np.flatnonzero(~small)
    pixels = [list(p) for p in blobs.pixels]
    keep = set(big.tolist())
    for j in np.flatnonzero(small):
        d = np.hypot(*(st[big, :2] - st[j, :2]).T)
        if d.min() <= reach:
            k = big[np.argmin(d)]
            pixels[k] = [np.concatenate([pixels[k][0], pixels[j][0]]),
                         np.concatenate([pixels[k][1], pixels[j][1]])]
        else:
            keep.add(int(j))
    order = sorted(keep)
    stats = [(*(w @ pts / w.sum()), w.sum() / 255.0) for pts, w in (pixels[k] for k in order)]
    return Blobs(np.array(stats, float).reshape(-1, 3), [tuple(pixels[k]) for k in order])


def detect(frame: np.ndarray, background: np.ndarray | float = 255.0, min_area: float = 4.0,
           ignore: Sequence[Box] = (STAMP_BOX,)) -> tuple[Blobs, Blobs]:
    """Fish and lure blobs of an RGB frame.

    Fish pixels are grey and darker than the background by more than DARK, lure pixels
    orange (its mask closed: the eye belongs to it). Components are found on the masks
    dilated by a pixel, and a small blob next to a large one is its tail fin, cut off by
    the sub-pixel stalk. Fish centroids are weighted by darkness (anti-aliased edges count
    in part). Blobs touching a box of ``ignore`` (the time stamp) are left out.
    """
    r, g, b = cv2.split(frame)
    grey = cv2.cvtColor(frame, cv2.COLOR_RGB2GRAY)
    if np.isscalar(background):
        dark = cv2.subtract(np.full_like(grey, int(background)), grey)
    else:
        dark = cv2.subtract(np.asarray(background, np.uint8), grey)
    chroma = cv2.subtract(cv2.max(cv2.max(r, g), b), cv2.min(cv2.min(r, g), b))
    lure = cv2.morphologyEx((cv2.subtract(r, b) > ORANGE).view(np.uint8), cv2.MORPH_CLOSE,
                            _KERNEL5)
    fish = ((dark > DARK) & (chroma < NEUTRAL)).view(np.uint8) & (1 - lure)
    fish_w = cv2.multiply(dark, fish, dtype=cv2.CV_32F)
    fish_b = _blobs(cv2.dilate(fish, _KERNEL3), fish_w, min_area, ignore)
    near = cv2.dilate(lure, _KERNEL5)
    eye = [k for k, (u, v, a) in enumerate(fish_b.stats) if a < EYE and near[round(v), round(u)]]
    if eye:  # the lure's dark eye, where it sticks out of the orange body
        keep = [k for k in range(len(fish_b.stats)) if k not in eye]
        fish_b = Blobs(fish_b.stats[keep], [fish_b.pixels[k] for k in keep])
    lure_b = _blobs(cv2.dilate(lure, _KERNEL3), lure * np.float32(255), min_area, ignore)
    return _join_fragments(fish_b, 0.3, 16.0), _join_fragments(lure_b, 0.3, 30.0)


def _split(pts: np.ndarray, w: np.ndarray, seeds: np.ndarray, iterations: int = 8
           ) -> np.ndarray:
    """Weighted k-means of a merged blob's pixels from ``seeds`` (k, 2): the k centres."""
    c = seeds.copy()
    for _ in range(iterations):
        near = np.argmin(((pts[:, None] - c[None]) ** 2).sum(-1), axis=1)
        for k in range(len(c)):
            wk = w * (near == k)
            if wk.sum() > 0:
                c[k] = wk @ pts / wk.sum()
    return c


class _Identities:
    """Identities of one class of agents over frames, in pixels.

    Blobs go to the predicted positions by an optimal assignment, gated by ``gate`` px per
    frame unseen; an agent left over whose prediction lies in a blob too large for the
    agents it has (a merge) joins it, and the blob is split between its agents by k-means.
    Positions from merged, split or partial blobs are reported NaN, but keep the identities
    going; blobs much smaller than one agent (fragments) are not used.
    """

    def __init__(self, n: int, gate: float, area: float, bounds: tuple[float, float],
                 initial: np.ndarray | None = None):
        self.last = np.full((n, 2), np.nan) if initial is None else np.array(initial, float)
        self.vel = np.zeros((n, 2))
        self.seen = np.where(np.isfinite(self.last).all(axis=1), 0, -1)
        self.gate, (self.small, self.large) = gate, bounds
        self.areas: list[float] = [area] * 25  # the expected single area, until measured
        self.unclean = 0

    def step(self, t: int, blobs: Blobs) -> np.ndarray:
        n = len(self.last)
        out = np.full((n, 2), np.nan)
        ref = float(np.median(self.areas))
        use = np.flatnonzero(blobs.stats[:, 2] >= FRAGMENT * ref)
        st = blobs.stats[use]
        if n == 0 or len(st) == 0:
            return out
        if len(st) == n:
            self.areas = (self.areas + st[:, 2].tolist())[-500:]
        gap = np.maximum(t - self.seen, 1)
        known = self.seen >= 0
        gate = self.gate * np.minimum(gap, 10)
        pred = np.where(known[:, None], self.last + self.vel * np.minimum(gap, PREDICT)[:, None],
                        0.0)
        dist = np.hypot(*(pred[:, None] - st[None, :, :2]).transpose(2, 0, 1))
        feasible = known[:, None] & (dist <= gate[:, None])
        cost = np.where(feasible, dist, np.where(known[:, None], 1e6, 1e3))  # new: leftovers
        members: dict[int, list[int]] = {}
        for i, j in zip(*linear_sum_assignment(cost), strict=True):
            if cost[i, j] < 1e6:
                members.setdefault(int(j), []).append(int(i))
        taken = {i for ids in members.values() for i in ids}
        holds = np.maximum(np.round(st[:, 2] / ref), 1)  # agents a blob's area can hold
        for i in np.argsort(dist.min(axis=1)):
            if i in taken or not known[i]:
                continue
            for j in np.argsort(dist[i]):
                if feasible[i, j] and j in members and st[j, 2] > self.large * ref \
                        and len(members[j]) < holds[j]:
                    members[int(j)].append(int(i))
                    break
        for j, ids in members.items():
            if len(ids) == 1:
                pos = st[j:j + 1, :2]
                clean = self.small * ref <= st[j, 2] <= self.large * ref
            else:
                pos, clean = _split(*blobs.pixels[use[j]], pred[ids]), False
            for i, p in zip(ids, pos, strict=True):
                if known[i]:
                    self.vel[i] = (p - self.last[i]) / gap[i] if clean else 0.5 * self.vel[i]
                self.last[i], self.seen[i] = p, t
                if clean:
                    out[i] = p
            self.unclean += 0 if clean else len(ids)
        return out


def track(source: str | Path | np.ndarray, roles: Sequence[str], *, fps: float | None = None,
          heights: Sequence[float] | None = None, background: str | np.ndarray = "white",
          camera: Camera | None = None, initial: np.ndarray | None = None,
          arena: Arena | None = None, max_jump: float = 0.05,
          lengths: tuple[float, float] = (FISH_LENGTH, LURE_LENGTH),
          fish_area: tuple[float, float] = (0.6, 1.5), lure_area: tuple[float, float] = (0.85, 1.2),
          min_area: float = 4.0, ignore: Sequence[Box] = (STAMP_BOX,)) -> Trajectory:
    """Track the agents of a video (a file, or RGB frames (T, H, W, 3)) into a Trajectory.

    ``roles`` names each agent ('fish' or 'robot', the orange lure); ``heights`` (m) are
    the heights they swim at (default: fish FISH_HEIGHT, robots LURE_HEIGHT).
    ``background``: 'white' (the known tank), 'median' (estimated from the video; needed
    with the ring insert, whose walls are grey) or a grey image. ``initial`` (N, 2) world
    positions fix the identities at the first frame; without it agents take the first
    blobs seen. ``max_jump`` (m per frame) gates the assignment. A blob whose area is
    outside ``fish_area`` (``lure_area``) times the usual one (measured; at first expected
    from ``lengths``, fish and lure, m) is partial or merged: its agents are NaN for that
    frame. Blobs touching a box of ``ignore`` (px x0, y0, x1, y1: the time stamp) are not
    used. Videos with trails drawn are not meant for tracking.
    """
    roles = tuple(roles)
    camera = camera or Camera()
    if heights is None:
        heights = [LURE_HEIGHT if r == ROBOT else FISH_HEIGHT for r in roles]
    z = np.asarray(heights, float)
    if isinstance(source, np.ndarray):
        frames, fps, name = iter(source), fps or 15.0, "frames"
    else:
        frames, _, vfps = video_frames(source)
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
        length = lengths[0] if role == FISH else lengths[1]
        scale = px_per_m / (1 - float(np.mean(z[idx])) / camera.height) if idx else px_per_m
        ids[role] = _Identities(len(idx), max_jump * px_per_m, SILHOUETTE * (length * scale) ** 2,
                                fish_area if role == FISH else lure_area, init)
    out = []
    for t, frame in enumerate(frames):
        blobs = dict(zip((FISH, ROBOT), detect(frame, bg, min_area, ignore), strict=True))
        uv = np.full((len(roles), 2), np.nan)
        for role, idx in groups.items():
            if idx:
                uv[idx] = ids[role].step(t, blobs[role])
        out.append(camera.to_world(uv, z))
    return Trajectory(np.array(out).reshape(len(out), len(roles), 2), float(fps), arena, roles,
                      provenance={"source": name, "tracker": "lure.track",
                                  "unclean": {r: ids[r].unclean for r in ids}})


def tracking_errors(tracked: np.ndarray, truth: np.ndarray, gate: float = 0.02
                    ) -> dict[str, float]:
    """CLEAR-MOT-style scores of tracked positions (T, N, 2) against the truth (T, N, 2).

    ``rms`` (m): tracked and true positions matched frame by frame (optimal assignment,
    pairs within ``gate`` m), the RMS distance of the pairs (the position accuracy);
    ``coverage``: the fraction of true positions matched; ``switches``: how often a
    tracked agent's matched true agent changes (identity swaps, as when two identical fish
    cross overlapped); ``identity_rms`` (m): the RMS with identities matched once for the
    whole clip (counts swaps as errors); ``tracked``: the fraction of positions not NaN.
    """
    t_count, n = truth.shape[:2]
    d = np.hypot(*(tracked[:, :, None] - truth[:, None, :]).transpose(3, 0, 1, 2))  # T,N,N
    pairs, last, switches = [], np.full(n, -1), 0
    for t in range(t_count):
        cost = np.where(np.isfinite(d[t]), d[t], 1e6)
        for i, j in zip(*linear_sum_assignment(cost), strict=True):
            if cost[i, j] <= gate:
                pairs.append(cost[i, j])
                switches += int(last[i] >= 0 and last[i] != j)
                last[i] = j
    with np.errstate(invalid="ignore"):
        mean = np.nanmean(np.where(np.isfinite(d), d, np.nan), axis=0)
    _, order = linear_sum_assignment(np.where(np.isfinite(mean), mean, 1e6))
    err = np.hypot(*(tracked - truth[:, order]).transpose(2, 0, 1))
    ok = np.isfinite(err)
    return {"rms": float(np.sqrt(np.mean(np.square(pairs)))) if pairs else float("nan"),
            "coverage": len(pairs) / (t_count * n), "switches": switches,
            "identity_rms": float(np.sqrt(np.mean(err[ok] ** 2))) if ok.any() else float("nan"),
            "tracked": float(ok.mean())}
