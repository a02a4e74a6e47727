"""The paper's kinematic simulation, fused into one numba kernel per population.

Each frame the robot perceives the replayed agents, its controller gives the change
of linear and angular speed, and the robot moves as a unicycle (``lure.controllers.spec.
ACTION``). A move that would leave the arena is clamped to ``margin`` from the wall
(and shortened back to the commanded length if the projection jumped further), and the
speed the robot perceives next is the distance it really moved. Individuals run
in parallel (numba ``prange``); a robot-step is one individual advanced one frame.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from numba import prange

from ..controllers import ControllerSpec
from ..controllers.network import as_weights, scratch_size, step
from ..geometry import arena_code, clamp_inside
from ..jit import kernel
from ..limits import MotionLimits
from ..perception import Normalisation, perceive
from .base import Scenario
from .stepper import Stepper


@kernel(inline=True)
def _advance(x: float, y: float, th: float, v: float, w: float, o0: float, o1: float,
             lim: np.ndarray, dt: float, akind: int, ap: np.ndarray, margin: float
             ) -> tuple[float, float, float, float, float, float, float]:
    """One frame of the unicycle from controller outputs (o0, o1): new x, y, th, v, w
    and cos th, sin th."""
    vn = min(max(v + lim[1] * o0, 0.0), lim[0])
    wn = min(max(w + lim[3] * o1, -lim[2]), lim[2])
    th = th + wn * dt
    if th > math.pi:
        th -= 2.0 * math.pi
    elif th <= -math.pi:
        th += 2.0 * math.pi
    c, s = math.cos(th), math.sin(th)
    nx = x + vn * dt * c
    ny = y + vn * dt * s
    cx, cy = clamp_inside(nx, ny, akind, ap, margin)
    if cx != nx or cy != ny:
        moved = math.sqrt((cx - x) ** 2 + (cy - y) ** 2)
        if moved > vn * dt:  # a radial projection in the ring can jump: shorten
            f = vn * dt / moved
            cx, cy = clamp_inside(x + (cx - x) * f, y + (cy - y) * f, akind, ap, margin)
            moved = math.sqrt((cx - x) ** 2 + (cy - y) ** 2)
        vn = moved / dt
    return cx, cy, th, vn, wn, c, s


@cache
def rollout_kernel(kind: int, n_in: int, hdim: int):
    """The fused rollout, compiled for one architecture: with ``n_in`` and ``hdim`` as
    constants LLVM unrolls and vectorises the matrix-vector loops about twice as well."""

    def rollout(genomes: np.ndarray, wres: np.ndarray, leak: float, oxy: np.ndarray,
                ocs: np.ndarray, init: np.ndarray, akind: int, ap: np.ndarray, norm: np.ndarray,
                lim: np.ndarray, dt: float, margin: float, out: np.ndarray) -> None:
        n_frames, m = oxy.shape[0], oxy.shape[1]
        for i in prange(genomes.shape[0]):
            g = genomes[i]
            inp = np.empty(n_in)
            dist = np.empty(m)
            order = np.empty(m, dtype=np.int64)
            r = np.zeros(hdim, dtype=np.float32)
            buf = np.zeros(scratch_size(hdim), dtype=np.float32)
            y = np.zeros(2)
            x, yy, th, v, w = init[0], init[1], init[2], init[3], init[4]
            c, s = math.cos(th), math.sin(th)
            vp, wp = v, w
            out[i, 0, 0] = x
            out[i, 0, 1] = yy
            for t in range(n_frames - 1):
                perceive(x, yy, c, s, v, vp, w, wp, oxy[t], ocs[t], akind, ap, norm, inp, dist,
                         order)
                step(kind, g, n_in, hdim, inp, wres, leak, r, buf, y)
                vp, wp = v, w
                x, yy, th, v, w, c, s = _advance(x, yy, th, v, w, y[0], y[1], lim, dt, akind,
                                                 ap, margin)
                out[i, t + 1, 0] = x
                out[i, t + 1, 1] = yy

    # one cache file per architecture: numba numbers the entries of a function's cache
    # index by count, and processes compiling different entries at once could swap them
    rollout.__qualname__ = f"rollout_{kind}_{n_in}_{hdim}"
    return kernel(parallel=True)(rollout)


@kernel()
def _advance_batch(state: np.ndarray, y: np.ndarray, lim: np.ndarray, dt: float, akind: int,
                   ap: np.ndarray, margin: float) -> None:
    """``_advance`` for a population; ``state`` (P, 7) as in ``perceive_batch``."""
    for i in range(state.shape[0]):
        st = state[i]
        st[4], st[6] = st[3], st[5]
        st[0], st[1], st[2], st[3], st[5], _, _ = _advance(st[0], st[1], st[2], st[3], st[5],
                                                           y[i, 0], y[i, 1], lim, dt, akind,
                                                           ap, margin)


class KinematicStepper(Stepper):
    def __init__(self, sim: KinematicSimulation, *args) -> None:
        super().__init__(*args)
        self.lim, self.margin = sim.limits.array(), sim.margin

    def advance(self, outputs: np.ndarray) -> None:
        _advance_batch(self.state, outputs, self.lim, self.dt, self.arena[0], self.arena[1],
                       self.margin)


class KinematicSimulation:
    """The robot as a point with a heading, moved exactly as its controller says."""

    name = "kinematic"

    def __init__(self, limits: MotionLimits | None = None, margin: float = 0.01):
        self.limits = limits or MotionLimits()
        self.margin = margin

    def stepper(self, spec: ControllerSpec, genomes: np.ndarray, scenario: Scenario,
                normalisation: Normalisation, first: int = 0) -> KinematicStepper:
        """The same robots, one frame at a time (for fish that react to them)."""
        return KinematicStepper(self, spec, genomes, scenario, normalisation)

    def rollout(self, spec: ControllerSpec, genomes: np.ndarray, scenario: Scenario,
                normalisation: Normalisation, first: int = 0) -> np.ndarray:
        """Robot positions (P, T, 2); deterministic, so ``first`` (the batch's offset in
        the population) changes nothing."""
        genomes = spec.weights(genomes)
        scenario.check(spec)
        akind, ap = arena_code(scenario.trial.arena)
        out = np.empty((genomes.shape[0], scenario.n_frames, 2))
        rollout_kernel(spec.code, spec.n_inputs, spec.n_hidden)(
            genomes, as_weights(spec.reservoir_t).reshape(-1), spec.leak, scenario.others_xy,
            scenario.others_heading, scenario.init, akind, ap, normalisation.array(),
            self.limits.array(), scenario.trial.dt, self.margin, out)
        return out
