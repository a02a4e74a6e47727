"""Genomes in, biomimetic scores out: a simulation run in scenarios, scored like fish.

The evaluation knows nothing of the optimiser; it maps a population (P, G) to the
score S (P,) and the five feature similarities (P, 5), averaged over its scenarios.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .controllers import ControllerSpec
from .features import FEATURES
from .focal import FocalScorer
from .perception import Normalisation
from .score import Scorer, similarity_batch
from .sim.base import Scenario, Simulation, make_scenario
from .trajectory import Trajectory


@dataclass(frozen=True)
class Scores:
    S: np.ndarray  # (P,)
    features: np.ndarray  # (P, 5) in FEATURES order

    def row(self, i: int) -> dict[str, float]:
        return {**dict(zip(FEATURES, map(float, self.features[i]), strict=True)),
                "S": float(self.S[i])}


class Evaluation:
    """Runs a population of controllers in each scenario and scores the robot's path."""

    def __init__(self, simulation: Simulation, spec: ControllerSpec, scenarios: list[Scenario],
                 scorer: Scorer, normalisation: Normalisation):
        if not scenarios:
            raise ValueError("an evaluation needs at least one scenario")
        self.simulation, self.spec, self.scenarios = simulation, spec, scenarios
        self.scorer, self.normalisation = scorer, normalisation
        self.focal = [FocalScorer(scorer, s.trial, s.focal, s.index) for s in scenarios]
        self.evaluations = 0

    @property
    def reactive(self) -> bool:
        """Whether the other agents are simulated fish reacting to the robot."""
        return hasattr(self.simulation, "rollout_group")

    def paths(self, genomes: np.ndarray, k: int = 0, first: int = 0) -> np.ndarray:
        """Robot positions (P, T, 2) in scenario ``k``."""
        return self.simulation.rollout(self.spec, genomes, self.scenarios[k], self.normalisation,
                                       first)

    def groups(self, genomes: np.ndarray, k: int = 0, first: int = 0) -> list[Trajectory]:
        """Scenario ``k``'s trial with each genome's robot in it (and, with reactive fish,
        the fish as they reacted to that robot)."""
        fs, sc = self.focal[k], self.scenarios[k]
        if not self.reactive:
            return [fs.robot_trajectory(p) for p in self.paths(genomes, k, first)]
        robot, fish = self.simulation.rollout_group(self.spec, genomes, sc, self.normalisation,
                                                    first)
        return [fs.robot_trajectory(r, f) for r, f in zip(robot, fish, strict=True)]

    def _scores(self, genomes: np.ndarray, k: int, first: int) -> np.ndarray:
        """(P, 6): I_D..I_W and S of each genome in scenario ``k``."""
        fs = self.focal[k]
        if not self.reactive:
            return fs.score_batch(self.paths(genomes, k, first))
        # the fish differ per individual: score each group with the general scorer
        counts = np.stack([[self.scorer.counts(g, strict=False)[f] for f in FEATURES]
                           for g in self.groups(genomes, k, first)])
        return similarity_batch(counts, fs.reference)

    def __call__(self, genomes: np.ndarray, first: int = 0) -> Scores:
        """Scores of ``genomes``, individuals ``first ..`` of the population."""
        genomes = np.atleast_2d(genomes)
        total = np.zeros((len(genomes), len(FEATURES) + 1))
        for k in range(len(self.scenarios)):
            total += self._scores(genomes, k, first)
        self.evaluations += len(genomes) * len(self.scenarios)
        mean = total / len(self.scenarios)
        return Scores(S=mean[:, -1], features=mean[:, :-1])

    def trajectories(self, genome: np.ndarray) -> list[Trajectory]:
        """The scenarios' trials with the robot driven by ``genome``."""
        return [self.groups(genome[None], k)[0] for k in range(len(self.scenarios))]


def scenarios_and_scorer(trials: Sequence[Trajectory], chosen: Sequence[int], focal: int,
                         steps: int | None) -> tuple[list[Scenario], Scorer]:
    """The robot's scenarios in trials ``chosen`` (first ``steps`` frames, replacing agent
    ``focal``) and the scorer whose reference is all the trials' fish."""
    scenarios = [make_scenario(trials[k], focal, steps, index=k) for k in chosen]
    return scenarios, Scorer([t.fish_only() for t in trials])
