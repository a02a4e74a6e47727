"""NSGA-III from DEAP with the paper's three objectives (Sim-MultiObj).

Objectives, all maximised: the fitness (S); genotypic diversity, the mean Euclidean
distance of a genome to the others of the pool; behavioural diversity, the mean
Euclidean distance of its descriptor (the five feature scores) to the others'. The
diversities depend on the pool, so they are recomputed whenever parents and offspring
are pooled for selection (mu + lambda). Variation is DEAP's: simulated binary crossover
with probability 0.8 and Gaussian mutation with probability 0.2 (``algorithms.varAnd``).
"""

from __future__ import annotations

import random
from math import comb

import numpy as np
from deap import algorithms, base, tools
from scipy.spatial.distance import cdist


class _Fitness(base.Fitness):
    weights = (1.0, 1.0, 1.0)


class Individual(list):
    """A genome as DEAP wants it: a list with a ``fitness``."""

    def __init__(self, values=()):
        super().__init__(values)
        self.fitness = _Fitness()
        self.score = float("nan")
        self.descriptor: np.ndarray | None = None


def mean_distance(x: np.ndarray) -> np.ndarray:
    """Mean Euclidean distance of each row to the other rows."""
    n = len(x)
    if n < 2:
        return np.zeros(n)
    return cdist(x, x).sum(axis=1) / (n - 1)


def reference_points(population: int, n_obj: int = 3) -> np.ndarray:
    """Das-Dennis uniform reference points, as many as fit in the population."""
    p = 1
    while comb(p + 1 + n_obj - 1, n_obj - 1) <= population:
        p += 1
    return tools.uniform_reference_points(n_obj, p)


class NSGA3:
    """NSGA-III (mu + lambda) over real-valued genomes."""

    name = "nsga3"
    cxpb, mutpb = 0.8, 0.2

    def __init__(self, n_params: int, population: int, seed: int, sigma0: float = 0.5,
                 eta: float = 15.0, mut_sigma: float = 0.1, mut_indpb: float = 0.05):
        self.rng = np.random.default_rng(seed)
        self.n, self.size, self.sigma0 = n_params, population, sigma0
        self.ref_points = reference_points(population)
        self.toolbox = base.Toolbox()
        self.toolbox.register("mate", tools.cxSimulatedBinary, eta=eta)
        self.toolbox.register("mutate", tools.mutGaussian, mu=0.0, sigma=mut_sigma,
                              indpb=mut_indpb)
        self.parents: list[Individual] = []
        self.best_genome: np.ndarray | None = None
        self.best_fitness = -np.inf

    def _seed_globals(self) -> None:
        """DEAP draws from ``random`` and numpy's global generator: seed both from ours."""
        s = int(self.rng.integers(2**32))
        random.seed(s)
        np.random.seed(s)  # noqa: NPY002 (selNSGA3 uses the global one)

    def ask(self) -> np.ndarray:
        if not self.parents:
            return self.rng.normal(0.0, self.sigma0, (self.size, self.n))
        self._seed_globals()
        offspring = algorithms.varAnd(self.parents, self.toolbox, self.cxpb, self.mutpb)
        return np.array(offspring, dtype=float)

    def tell(self, genomes: np.ndarray, fitness: np.ndarray, descriptors: np.ndarray) -> None:
        new = []
        for g, f, d in zip(genomes, fitness, descriptors, strict=True):
            ind = Individual(map(float, g))
            ind.score, ind.descriptor = float(f), np.asarray(d, dtype=float)
            new.append(ind)
        pool = self.parents + new
        genes = np.array(pool, dtype=float)
        behaviour = np.array([ind.descriptor for ind in pool])
        geno, pheno = mean_distance(genes), mean_distance(behaviour)
        for ind, gd, bd in zip(pool, geno, pheno, strict=True):
            ind.fitness.values = (ind.score, float(gd), float(bd))
        self._seed_globals()
        self.parents = tools.selNSGA3(pool, self.size, self.ref_points) if self.parents else new
        i = int(np.argmax(fitness))
        if fitness[i] > self.best_fitness:
            self.best_fitness, self.best_genome = float(fitness[i]), np.array(genomes[i])
