"""Fish that react to the robot: the replayed agents replaced by the calibrated fish model.

``ReactiveFish(backend)`` wraps a simulation (kinematic or physics). Each individual of
the population gets its own group of model fish (one replica of ``lure.fishmodel``,
started where the recorded fish are at frame 0), which perceives the robot as a
conspecific; robot and fish advance frame by frame in a closed loop. The robot perceives
the fish as it perceives replayed ones: positions, and headings from their last motion.
"""

from __future__ import annotations

import numpy as np

from ..controllers import ControllerSpec
from ..fishmodel import FishParams, calibrated
from ..fishmodel import model as fish_model
from ..perception import Normalisation
from .base import Scenario


def _heading_vectors(now: np.ndarray, before: np.ndarray) -> np.ndarray:
    """Unit vectors of the last motion (..., 2); NaN where an agent did not move."""
    d = now - before
    n = np.hypot(d[..., 0], d[..., 1])[..., None]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 1e-9, d / n, np.nan)


class ReactiveFish:
    """A simulation whose other agents are live model fish reacting to the robot."""

    def __init__(self, backend, params: FishParams | None = None, seed: int = 0):
        self.backend = backend
        self.params = params or calibrated()
        self.seed = seed
        self.name = f"{backend.name}+fish-model"
        self.limits = backend.limits

    def rollout_group(self, spec: ControllerSpec, genomes: np.ndarray, scenario: Scenario,
                      normalisation: Normalisation, first: int = 0
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Robot (P, T, 2) and fish (P, T, M, 2) positions; individual i of this batch is
        individual ``first + i`` of the population (its fish replica's seed)."""
        st = self.backend.stepper(spec, genomes, scenario, normalisation, first)
        p_count, n_frames = st.state.shape[0], scenario.n_frames
        arena, m = scenario.trial.arena, scenario.others_xy.shape[1]
        start = arena.clamp(np.nan_to_num(scenario.others_xy[0], nan=0.5), 0.01)
        cs0 = np.nan_to_num(scenario.others_heading[0], nan=0.0)
        seeds = [np.random.SeedSequence([self.seed, scenario.index or 0, first + i])
                 for i in range(p_count)]
        fish_state = fish_model.init_state(arena, m, self.params, seeds, positions=start,
                                           headings=np.arctan2(cs0[:, 1], cs0[:, 0]))
        prm = self.params.kernel_array()
        robot = np.empty((p_count, n_frames, 2))
        fish = np.empty((p_count, n_frames, m, 2))
        robot[:, 0], fish[:, 0] = st.xy, start
        cs = np.broadcast_to(scenario.others_heading[0], (p_count, m, 2)).copy()
        for t in range(n_frames - 1):
            if t > 0:
                cs = _heading_vectors(fish[:, t], fish[:, t - 1])
            st.step(fish[:, t], cs)
            robot[:, t + 1] = st.xy
            v = (robot[:, t + 1] - robot[:, t]) / scenario.trial.dt
            fish[:, t + 1] = fish_model.run(fish_state, arena, self.params, 1,
                                            scenario.trial.fps, robot[:, t + 1, None],
                                            v[:, None], prm=prm)[0]
        return robot, fish

    def rollout(self, spec: ControllerSpec, genomes: np.ndarray, scenario: Scenario,
                normalisation: Normalisation, first: int = 0) -> np.ndarray:
        return self.rollout_group(spec, genomes, scenario, normalisation, first)[0]
