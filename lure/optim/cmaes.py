"""CMA-ES from ``cma``, maximising one fitness (Sim-MonoObj)."""

from __future__ import annotations

import cma
import numpy as np


class CMAES:
    """Ask/tell wrapper of ``cma.CMAEvolutionStrategy`` (which minimises)."""

    name = "cmaes"

    def __init__(self, n_params: int, population: int, seed: int, sigma0: float = 0.5):
        # cma draws from numpy's global generator; keep our own copy of its state so
        # that each ask() is reproducible whatever else used the global one.
        np.random.seed(seed % 2**32)  # noqa: NPY002 (cma uses the global one)
        self.es = cma.CMAEvolutionStrategy(np.zeros(n_params), sigma0, {
            "popsize": population, "seed": seed % 2**32 or 1, "verbose": -9,
            "CMA_diagonal": n_params > 1000,  # full covariance of 3000 genes is too slow
        })
        self._rng_state = np.random.get_state()  # noqa: NPY002
        self.best_genome: np.ndarray | None = None
        self.best_fitness = -np.inf

    def ask(self) -> np.ndarray:
        np.random.set_state(self._rng_state)  # noqa: NPY002
        genomes = np.array(self.es.ask())
        self._rng_state = np.random.get_state()  # noqa: NPY002
        return genomes

    def tell(self, genomes: np.ndarray, fitness: np.ndarray,
             descriptors: np.ndarray | None = None) -> None:
        self.es.tell(list(genomes), list(-np.asarray(fitness, dtype=float)))
        i = int(np.argmax(fitness))
        if fitness[i] > self.best_fitness:
            self.best_fitness, self.best_genome = float(fitness[i]), np.array(genomes[i])
