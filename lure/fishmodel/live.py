"""Live mode: model fish stepped frame by frame beside other agents (robots, lures).

Other agents are perceived exactly like conspecifics: their position (extrapolated within
the frame with the velocity seen over the last frame) attracts, their heading (from that
velocity) aligns. Stepping a group without other agents gives the same fish as
``simulate`` with the same seed and no burn-in.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..arena import Arena
from ..trajectory import FISH, ROBOT, Trajectory
from . import model
from .params import FishParams

RobotPolicy = Callable[[int, np.ndarray], np.ndarray]


class LiveFishGroup:
    """N model fish that react to other agents, one 15 FPS frame at a time."""

    def __init__(self, arena: Arena, n_fish: int, params: FishParams | None = None,
                 fps: float = model.FPS, noise: bool = True):
        self.arena, self.n_fish, self.fps, self.noise = arena, int(n_fish), float(fps), noise
        self.params = params or FishParams()
        self._prm = self.params.kernel_array()
        self.state: model.State | None = None
        self._noise_rng: np.random.Generator | None = None
        self._last_other: np.ndarray | None = None
        self.frame = 0

    def reset(self, seed: int = 0, positions: np.ndarray | None = None,
              headings: np.ndarray | None = None, burn_in: float = 0.0) -> np.ndarray:
        """Start again (fish at random or given places); returns frame 0's positions (N, 2).

        ``burn_in`` seconds are simulated first without other agents.
        """
        sim_ss, noise_ss = np.random.SeedSequence(seed).spawn(1)[0].spawn(2)
        self.state = model.init_state(self.arena, self.n_fish, self.params, [sim_ss],
                                      t=-float(burn_in), positions=positions,
                                      headings=headings)
        n_burn = int(round(burn_in * self.fps))
        if n_burn:
            model.run(self.state, self.arena, self.params, n_burn, self.fps, prm=self._prm)
        self.state.t = 0.0
        self._noise_rng = np.random.default_rng(noise_ss)
        self._last_other = None
        self.frame = 0
        return self._observe(self.state.positions[0])

    @property
    def positions(self) -> np.ndarray:
        """True (noise-free) positions of the fish now, (N, 2)."""
        self._check()
        return self.state.positions[0]

    def step(self, other_xy: np.ndarray | None = None) -> np.ndarray:
        """Advance one frame with other agents at ``other_xy`` (M, 2) now; positions (N, 2).

        NaN rows are agents not seen this frame. The returned positions carry the
        parameters' tracking noise when ``noise`` is set.
        """
        self._check()
        if other_xy is None or len(other_xy) == 0:
            oxy = ov = None
            self._last_other = None
        else:
            cur = np.asarray(other_xy, dtype=float).reshape(-1, 2)
            prev = self._last_other
            vel = np.zeros_like(cur) if prev is None or prev.shape != cur.shape \
                else (cur - prev) * self.fps
            vel = np.where(np.isfinite(vel), vel, 0.0)
            self._last_other = cur.copy()
            oxy, ov = cur[None], vel[None]
        out = model.run(self.state, self.arena, self.params, 1, self.fps, oxy, ov,
                        prm=self._prm)
        self.frame += 1
        return self._observe(out[0, 0])

    def _observe(self, xy: np.ndarray) -> np.ndarray:
        if not self.noise or self.params.noise <= 0:
            return xy.copy()
        return xy + self._noise_rng.normal(0.0, self.params.noise, xy.shape)

    def _check(self) -> None:
        if self.state is None:
            raise RuntimeError("call reset() before stepping a LiveFishGroup")


def run_live(arena: Arena, n_fish: int, n_frames: int,
             robot: RobotPolicy | np.ndarray | None = None, seed: int = 0,
             params: FishParams | None = None, fps: float = model.FPS, noise: bool = True,
             burn_in: float = 0.0) -> Trajectory:
    """A closed-loop trial: fish (first) and robots (last) in one Trajectory.

    ``robot`` is either an array ``(n_frames, M, 2)`` of robot positions, or a policy
    ``policy(frame, fish_xy) -> (M, 2)`` called with the fish positions observed at that
    frame (closed loop). The fish of frame ``f + 1`` react to the robots of frame ``f``.
    """
    group = LiveFishGroup(arena, n_fish, params, fps, noise)
    fish = np.empty((n_frames, n_fish, 2))
    fish[0] = group.reset(seed, burn_in=burn_in)
    robots: list[np.ndarray] = []
    for f in range(n_frames):
        if robot is None:
            r_xy = np.empty((0, 2))
        elif callable(robot):
            r_xy = np.asarray(robot(f, fish[f]), dtype=float).reshape(-1, 2)
        else:
            r_xy = np.asarray(robot[f], dtype=float).reshape(-1, 2)
        robots.append(r_xy)
        if f + 1 < n_frames:
            fish[f + 1] = group.step(r_xy)
    m = robots[0].shape[0]
    pos = np.concatenate([fish, np.stack(robots)], axis=1) if m else fish
    return Trajectory(pos, fps, arena, roles=(FISH,) * n_fish + (ROBOT,) * m,
                      provenance={"name": f"fishmodel_live_{seed}", "source": "lure.fishmodel",
                                  "seed": int(seed), "mode": "live",
                                  "model_version": model.MODEL_VERSION,
                                  "params": group.params.to_dict()})
