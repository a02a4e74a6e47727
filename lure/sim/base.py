"""The small interface every simulation implements, and the scenario it runs.

A ``Scenario`` is one recorded trial in which the robot replaces one fish (the
focal agent); the other agents are replayed. A ``Simulation`` turns a population of
genomes into the robot's paths in that scenario: ``rollout(spec, genomes, scenario)``
returns positions (P, T, 2) in metres sampled at the trial's frame rate.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..controllers import ControllerSpec
from ..limits import MotionLimits
from ..perception import Normalisation, heading_vectors, n_inputs
from ..trajectory import Trajectory


@dataclass(frozen=True)
class Scenario:
    trial: Trajectory
    focal: int
    others_xy: np.ndarray  # (T, M, 2)
    others_heading: np.ndarray  # (T, M, 2) (cos, sin); NaN where unknown
    init: np.ndarray  # x, y, heading, v, w of the robot at frame 0
    index: int | None = None  # the trial's index in its data set (left out of the reference)

    @property
    def n_frames(self) -> int:
        return self.others_xy.shape[0]

    @property
    def n_inputs(self) -> int:
        return n_inputs(self.others_xy.shape[1])

    def check(self, spec: ControllerSpec) -> None:
        """Refuse a controller whose input count does not match this scenario's agents."""
        if spec.n_inputs != self.n_inputs:
            raise ValueError(f"controller has {spec.n_inputs} inputs; this scenario gives "
                             f"{self.n_inputs} ({self.others_xy.shape[1]} other agents)")


def make_scenario(trial: Trajectory, focal: int = 0, n_frames: int | None = None,
                  index: int | None = None) -> Scenario:
    """Prepare ``trial`` (first ``n_frames`` frames) for a robot replacing agent ``focal``;
    ``index`` is the trial's position in the reference data set, if it is in it."""
    trial.require_identities("replay")
    if trial.arena is None:
        raise ValueError(f"{trial.name}: replay needs an arena")
    if not 0 <= focal < trial.n_agents:
        raise ValueError(f"{trial.name}: focal agent {focal} out of range")
    if n_frames is not None:
        if n_frames < 3:
            raise ValueError("a rollout needs at least 3 frames")
        trial = trial.frames(0, n_frames)
    others = [i for i in range(trial.n_agents) if i != focal]
    xy = trial.positions[:, focal]
    ok = np.flatnonzero(np.isfinite(xy).all(axis=1))
    if ok.size == 0:
        raise ValueError(f"{trial.name}: agent {focal} is never tracked")
    t0 = ok[0]
    h = trial.heading[t0, focal]
    init = np.array([*trial.arena.clamp(xy[t0], 0.01), h if np.isfinite(h) else 0.0,
                     min(float(np.nan_to_num(trial.speed[t0, focal])), MotionLimits().v_max),
                     0.0])
    return Scenario(trial, focal, np.ascontiguousarray(trial.positions[:, others]),
                    heading_vectors(trial.heading[:, others]), init, index)


def default_normalisation(trial: Trajectory, limits: MotionLimits) -> Normalisation:
    return Normalisation(distance=trial.arena.max_distance, wall=trial.arena.max_wall_distance,
                         speed=limits.v_max, angular_speed=limits.w_max)


class Simulation(Protocol):
    """What the evaluation needs from a simulation."""

    name: str
    limits: MotionLimits

    def rollout(self, spec: ControllerSpec, genomes: np.ndarray, scenario: Scenario,
                normalisation: Normalisation, first: int = 0) -> np.ndarray:
        """Robot positions (P, T, 2). Genome i is individual ``first + i`` of the
        population: any random draw depends on that index, never on the batch."""
        ...
