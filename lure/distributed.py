"""Population evaluation through the standard ``concurrent.futures.Executor`` interface.

- in-process (``Evaluation`` itself; the default),
- a local process pool (``workers=N``: ``concurrent.futures.ProcessPoolExecutor``),
- Dask distributed (``scheduler=ADDRESS``, or ``"local"`` for a ``LocalCluster``; the
  ``dask`` extra), e.g. a ``dask-scheduler`` or a dask-jobqueue SLURM cluster.

The trials and the run configuration are sent once per worker (the process pool's
initializer; a Dask ``WorkerPlugin``, which also reaches workers that join later), each
worker builds its own evaluation once, and a generation ships only genome chunks. Every
random draw depends on an individual's index in the population, never on its chunk, so
results are identical for any executor and worker count. A chunk lost with its worker is
evaluated again elsewhere (Dask reschedules it; a broken process pool is rebuilt and
the unfinished chunks resubmitted).
"""

from __future__ import annotations

import hashlib
import multiprocessing
import os
import pickle
from concurrent.futures import BrokenExecutor, Executor, ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from .evaluation import Evaluation, Scores

_EVALUATIONS: dict[str, Evaluation] = {}  # per worker process: key -> evaluation


@dataclass(frozen=True)
class Recipe:
    """What a worker needs to build the evaluation: the run config and the trials."""

    config: dict[str, Any]
    trials: list

    @property
    def key(self) -> str:
        return hashlib.sha256(pickle.dumps((self.config, len(self.trials)))).hexdigest()[:16]


def _single_threaded() -> None:
    """One core per worker: no numba or MuJoCo thread pools inside workers."""
    os.environ["LURE_PHYSICS_THREADS"] = "1"
    try:
        import numba
        numba.set_num_threads(1)
    except (ImportError, ValueError):
        pass


def install(key: str, recipe: Recipe) -> None:
    """Build and keep the evaluation in this process (worker start-up)."""
    if key not in _EVALUATIONS:
        from .evolution import RunConfig, build_evaluation  # noqa: PLC0415 (avoid a cycle)
        _single_threaded()
        _EVALUATIONS[key] = build_evaluation(RunConfig.from_dict(recipe.config),
                                             recipe.trials)[0]


def evaluate_chunk(key: str, genomes: np.ndarray, first: int) -> np.ndarray:
    """(n, 6) scores of a chunk of the population, on a worker that installed ``key``."""
    ev = _EVALUATIONS.get(key)
    if ev is None:
        raise RuntimeError(f"evaluation {key} is not installed on this worker")
    s = ev(genomes, first)
    return np.column_stack([s.features, s.S])


def dask_plugin(key: str, recipe: Recipe) -> Any:
    """A Dask ``WorkerPlugin`` installing the evaluation on every worker, once."""
    from distributed import WorkerPlugin

    class LureEvaluation(WorkerPlugin):
        def setup(self, worker: Any) -> None:
            install(key, recipe)

    return LureEvaluation()


class ExecutorEvaluation:
    """An ``Evaluation`` whose populations are evaluated in chunks on an executor."""

    def __init__(self, local: Evaluation, recipe: Recipe, executor: Executor | None = None,
                 workers: int = 2, client: Any = None, chunks: int | None = None,
                 owns_client: bool = False):
        self.local, self.recipe, self.key = local, recipe, recipe.key
        self.spec, self.scenarios = local.spec, local.scenarios
        self.simulation, self.normalisation = local.simulation, local.normalisation
        self.client, self.workers, self.owns_client = client, workers, owns_client
        self.chunks = chunks or workers  # one chunk per worker: per-chunk set-up is not free
        self._local_cluster = getattr(client, "_lure_local_cluster", False)
        if client is not None:
            client.register_plugin(dask_plugin(self.key, recipe), name=f"lure-{self.key}")
            self.executor = client.get_executor(pure=False)
        else:
            self.executor = executor or self._process_pool()

    @property
    def evaluations(self) -> int:
        return self.local.evaluations

    @evaluations.setter
    def evaluations(self, n: int) -> None:
        self.local.evaluations = n

    def _process_pool(self) -> ProcessPoolExecutor:
        # spawn, not fork: the parent's numba (OpenMP) and MuJoCo threads must not be forked
        return ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=install, initargs=(self.key, self.recipe))

    def __call__(self, genomes: np.ndarray, first: int = 0) -> Scores:
        genomes = np.atleast_2d(np.asarray(genomes, dtype=float))
        bounds = np.linspace(0, len(genomes), min(self.chunks, len(genomes)) + 1).astype(int)
        parts = [(a, b) for a, b in zip(bounds[:-1], bounds[1:], strict=True) if b > a]
        results: dict[int, np.ndarray] = {}
        for _attempt in range(3):
            futures = {}
            try:
                for a, b in parts:
                    if a not in results:
                        futures[a] = self.executor.submit(evaluate_chunk, self.key,
                                                          genomes[a:b], first + a)
                for a, f in futures.items():
                    results[a] = f.result()
                break
            except BrokenExecutor:  # a pool worker died: rebuild, resubmit what is missing
                for a, f in futures.items():
                    if a not in results and f.done() and f.exception() is None:
                        results[a] = f.result()
                self.executor.shutdown(wait=False, cancel_futures=True)
                self.executor = self._process_pool()
        else:
            raise RuntimeError("population evaluation failed three times in a row")
        table = np.concatenate([results[a] for a, _ in parts])
        self.local.evaluations += len(genomes) * len(self.scenarios)
        return Scores(S=table[:, -1], features=table[:, :-1])

    def trajectories(self, genome: np.ndarray) -> list:
        return self.local.trajectories(genome)

    def close(self) -> None:
        """Shut the pool down, or the Dask client (and the LocalCluster) this started."""
        if self.client is None:
            self.executor.shutdown(wait=True)
        elif self.owns_client:
            cluster = getattr(self.client, "cluster", None) if self._local_cluster else None
            self.client.close()
            if cluster is not None:
                cluster.close()


def start_dask(scheduler: str, workers: int = 2) -> Any:
    """A Dask client: ``"local"`` starts a LocalCluster of single-threaded workers."""
    try:
        from distributed import Client, LocalCluster
    except ImportError as e:
        raise ImportError("--scheduler needs Dask: python -m pip install -e '.[dask]'") from e
    if scheduler == "local":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
        client._lure_local_cluster = True
        return client
    return Client(scheduler)
