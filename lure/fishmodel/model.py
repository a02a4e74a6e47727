"""Batch simulation: independent replicas of N fish, sampled at 15 FPS."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..arena import Arena, RingArena, SquareArena
from ..trajectory import Trajectory
from . import kernel
from .params import FishParams

MODEL_VERSION = "1"  # bump when a change alters the output for the same params and seed
FPS = 15.0
BURN_IN_S = 10.0  # simulated before the first output frame, to forget the initial state


def encode_arena(arena: Arena) -> tuple[int, np.ndarray]:
    """The kernel's arena code and geometry array."""
    if isinstance(arena, SquareArena):
        return kernel.SQUARE, np.array(arena.bounds, dtype=float)
    if isinstance(arena, RingArena):
        return kernel.RING, np.array([*arena.centre, arena.r_inner, arena.r_outer], dtype=float)
    raise TypeError(f"the fish model supports SquareArena and RingArena, not {type(arena)}")


def random_inside(arena: Arena, n: int, rng: np.random.Generator, margin: float) -> np.ndarray:
    """``n`` positions drawn uniformly inside the arena, at least ``margin`` from walls."""
    x0, y0, x1, y1 = arena.bounds
    out = np.empty((0, 2))
    while len(out) < n:
        pts = rng.uniform((x0, y0), (x1, y1), size=(4 * n, 2))
        out = np.concatenate([out, pts[arena.contains(pts, margin + 1e-6)]])
    return out[:n]


@dataclass
class State:
    """Kernel state of R replicas of N fish (see ``kernel`` for the meaning of each array)."""

    t0: np.ndarray
    px: np.ndarray
    py: np.ndarray
    phi: np.ndarray
    v0: np.ndarray
    tau: np.ndarray
    rng: np.ndarray  # (R,) uint64
    t: float  # current time (s)
    tau0: float  # speed relaxation time, to evaluate positions between kicks

    @property
    def positions(self) -> np.ndarray:
        """Positions at time ``t``, shape (R, N, 2) (no tracking noise)."""
        return self.at(self.t)

    def at(self, t: float) -> np.ndarray:
        s = self.v0 * self.tau0 * (1.0 - np.exp(-(t - self.t0) / self.tau0))
        return np.stack([self.px + s * np.cos(self.phi), self.py + s * np.sin(self.phi)], -1)


def init_state(arena: Arena, n_fish: int, params: FishParams,
               seeds: list[np.random.SeedSequence], t: float = 0.0,
               positions: np.ndarray | None = None,
               headings: np.ndarray | None = None) -> State:
    """Fish at rest at random (or given) places; each starts its first kick within tau_mean.

    Replica ``k`` depends only on ``seeds[k]``: its initial state is drawn from one child
    of it, the kernel's random stream is seeded from another.
    """
    n_rep = len(seeds)
    shape = (n_rep, n_fish)
    xy, phi, first = np.empty((*shape, 2)), np.empty(shape), np.empty(shape)
    rng_state = np.empty(n_rep, dtype=np.uint64)
    for k, ss in enumerate(seeds):
        init_ss, kern_ss = ss.spawn(2)
        g = np.random.default_rng(init_ss)
        xy[k] = random_inside(arena, n_fish, g, params.margin) if positions is None \
            else np.asarray(positions, dtype=float).reshape(n_fish, 2)
        phi[k] = g.uniform(-np.pi, np.pi, n_fish) if headings is None \
            else np.asarray(headings, dtype=float).reshape(n_fish)
        first[k] = g.uniform(0.0, params.tau_mean, n_fish)
        rng_state[k] = kern_ss.generate_state(1, np.uint64)[0]
    return State(t0=np.full(shape, t), px=xy[..., 0].copy(), py=xy[..., 1].copy(),
                 phi=phi, v0=np.zeros(shape), tau=first, rng=rng_state, t=t,
                 tau0=params.tau0)


def run(state: State, arena: Arena, params: FishParams, n_frames: int, fps: float = FPS,
        others_xy: np.ndarray | None = None, others_v: np.ndarray | None = None,
        prm: np.ndarray | None = None) -> np.ndarray:
    """Advance ``state`` by ``n_frames`` in place; true positions, shape (n_frames, R, N, 2)."""
    n_rep, n_fish = state.t0.shape
    if others_xy is None:
        others_xy = np.empty((n_rep, 0, 2))
        others_v = np.empty((n_rep, 0, 2))
    elif others_v is None:
        others_v = np.zeros_like(others_xy)
    kind, geo = encode_arena(arena)
    out = np.empty((n_frames, n_rep, n_fish, 2))
    prm = params.kernel_array() if prm is None else prm
    kernel.advance(state.t0, state.px, state.py, state.phi, state.v0, state.tau, state.rng,
                   prm, kind, geo, np.ascontiguousarray(others_xy, dtype=float),
                   np.ascontiguousarray(others_v, dtype=float), state.t, 1.0 / fps, out)
    state.t += n_frames / fps
    return out


def tracking_noise(positions: np.ndarray, sigma: float, seed: np.random.SeedSequence
                   ) -> np.ndarray:
    """Positions plus i.i.d. Gaussian noise of s.d. ``sigma`` (m) on each coordinate."""
    if sigma <= 0:
        return positions
    return positions + np.random.default_rng(seed).normal(0.0, sigma, positions.shape)


def simulate(arena: Arena, n_fish: int, n_frames: int, seed: int = 0,
             params: FishParams | None = None, replicas: int = 1, fps: float = FPS,
             burn_in: float = BURN_IN_S, noise: bool = True) -> list[Trajectory]:
    """``replicas`` independent trials of ``n_fish`` fish, ``n_frames`` frames each.

    Replica ``k`` is a function of ``(seed, k)`` only (a child of ``SeedSequence(seed)``),
    so asking for more replicas never changes the first ones. ``noise`` adds the
    parameters' tracking noise to the returned positions.
    """
    params = params or FishParams()
    if n_fish < 1 or n_frames < 1 or replicas < 1:
        raise ValueError("n_fish, n_frames and replicas must be positive")
    children = np.random.SeedSequence(seed).spawn(replicas)
    pairs = [c.spawn(2) for c in children]
    state = init_state(arena, n_fish, params, [p[0] for p in pairs], t=-burn_in)
    n_burn = int(round(burn_in * fps))
    if n_burn:
        run(state, arena, params, n_burn, fps)
        state.t = 0.0
    pos = np.concatenate([state.positions[None], run(state, arena, params, n_frames - 1, fps)])
    out = []
    for k in range(replicas):
        p = tracking_noise(pos[:, k], params.noise, pairs[k][1]) if noise else pos[:, k]
        out.append(Trajectory(p, fps, arena, provenance={
            "name": f"fishmodel_{k + 1:02d}", "source": "lure.fishmodel", "seed": int(seed),
            "replica": k, "model_version": MODEL_VERSION, "params": params.to_dict()}))
    return out
