"""Optimisers behind an ask/tell boundary; they know nothing of fish.

``ask()`` returns a population of genomes (P, G); ``tell(genomes, fitness,
descriptors)`` takes one fitness to maximise per genome and a behaviour descriptor
vector per genome (used by NSGA-III's behavioural-diversity objective). Each optimiser
pickles whole, random state included, so a checkpoint is one ``pickle.dump``.
"""

from .cmaes import CMAES
from .nsga3 import NSGA3

ALGORITHMS = {"cmaes": CMAES, "nsga3": NSGA3}


def make_optimiser(algo: str, n_params: int, population: int, seed: int, sigma0: float = 0.5):
    """An optimiser by name (``cmaes`` or ``nsga3``)."""
    try:
        cls = ALGORITHMS[algo]
    except KeyError:
        raise ValueError(f"unknown algorithm {algo!r}; expected one of {sorted(ALGORITHMS)}") \
            from None
    return cls(n_params, population, seed, sigma0=sigma0)


__all__ = ["ALGORITHMS", "CMAES", "NSGA3", "make_optimiser"]
