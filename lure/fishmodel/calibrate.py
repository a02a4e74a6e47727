"""Fit the fish model to real fish-only trials: CMA-ES maximising the biomimetic score S.

Each candidate parameter vector (scaled to [0, 1] within ``BOUNDS``) simulates
``replicas`` groups of as many fish as the data for ``minutes`` each; their feature
histograms are pooled and scored against the pooled training trials. All candidates of
a generation share one seed (common random numbers); the seed changes per generation.
The CMA-ES state is checkpointed atomically after every generation, so an interrupted
run resumes where it stopped.
"""

from __future__ import annotations

import pickle
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..arena import Arena
from ..atomic import write_pickle
from ..features import FEATURES
from ..score import Scorer, summarise
from ..trajectory import Trajectory
from .model import FPS, MODEL_VERSION, simulate
from .params import BOUNDS, FishParams


def to_unit(params: FishParams, names: Sequence[str] = tuple(BOUNDS)) -> np.ndarray:
    """Parameters mapped to [0, 1] within their search bounds."""
    return np.array([(getattr(params, k) - BOUNDS[k][0]) / (BOUNDS[k][1] - BOUNDS[k][0])
                     for k in names]).clip(0.0, 1.0)


def from_unit(x: np.ndarray, base: FishParams, names: Sequence[str] = tuple(BOUNDS)
              ) -> FishParams:
    """Inverse of ``to_unit``; ``tau_mean`` is kept at least ``tau_min``."""
    vals = {k: BOUNDS[k][0] + float(np.clip(u, 0, 1)) * (BOUNDS[k][1] - BOUNDS[k][0])
            for k, u in zip(names, x, strict=True)}
    tau_min = vals.get("tau_min", base.tau_min)
    vals["tau_mean"] = max(vals.get("tau_mean", base.tau_mean), tau_min)
    return base.with_values(**vals)


def pooled_score(scorer: Scorer, trials: Sequence[Trajectory]) -> dict[str, float]:
    """S of the feature histograms of ``trials`` pooled (whole groups)."""
    counts = [scorer.counts(t, focal=None) for t in trials]
    return scorer.score_counts({k: np.sum([c[k] for c in counts], axis=0) for k in FEATURES})


@dataclass
class Objective:
    """Pooled S of simulated groups against the training trials."""

    train: Sequence[Trajectory]
    arena: Arena
    n_fish: int
    minutes: float = 5.0
    replicas: int = 4
    base: FishParams = field(default_factory=FishParams)
    scorer: Scorer = field(init=False)

    def __post_init__(self) -> None:
        self.scorer = Scorer(self.train)

    def simulate(self, params: FishParams, seed: int, replicas: int | None = None,
                 minutes: float | None = None) -> list[Trajectory]:
        n_frames = int(round((minutes or self.minutes) * 60 * FPS))
        return simulate(self.arena, self.n_fish, n_frames, seed, params,
                        replicas or self.replicas)

    def __call__(self, x: np.ndarray, seed: int) -> float:
        return pooled_score(self.scorer, self.simulate(from_unit(x, self.base), seed))["S"]


def run_cma(objective: Objective, generations: int, popsize: int, seed: int,
            checkpoint: Path | None = None, sigma0: float = 0.2,
            progress: bool = True) -> dict[str, Any]:
    """CMA-ES on ``objective`` (maximised); resumes from ``checkpoint`` when it exists."""
    import cma
    from tqdm import tqdm

    state: dict[str, Any] | None = None
    if checkpoint is not None and checkpoint.exists():
        with open(checkpoint, "rb") as f:
            state = pickle.load(f)
        if state.get("popsize") != popsize or state.get("seed") != seed:
            raise ValueError(f"{checkpoint}: checkpoint from a run with other popsize/seed; "
                             "delete it to start afresh")
    if state is None:
        es = cma.CMAEvolutionStrategy(to_unit(objective.base), sigma0, {
            "bounds": [0.0, 1.0], "popsize": popsize, "seed": seed + 1, "verbose": -9})
        state = {"es": es, "gen": 0, "history": [], "best_x": None, "best_f": -np.inf,
                 "popsize": popsize, "seed": seed, "elapsed": 0.0}
    es = state["es"]
    bar = tqdm(total=generations, initial=min(state["gen"], generations), disable=not progress,
               desc="calibrate", unit="gen")
    while state["gen"] < generations:
        t0 = time.perf_counter()
        gen_seed = int(np.random.SeedSequence([seed, state["gen"]]).generate_state(1)[0])
        xs = es.ask()
        fs = [objective(np.asarray(x), gen_seed) for x in xs]
        es.tell(xs, [-f for f in fs])
        k = int(np.argmax(fs))
        if fs[k] > state["best_f"]:
            state["best_f"], state["best_x"] = float(fs[k]), np.asarray(xs[k]).copy()
        state["history"].append({"gen": state["gen"], "max": float(fs[k]),
                                 "mean": float(np.mean(fs)), "sigma": float(es.sigma)})
        state["gen"] += 1
        state["elapsed"] += time.perf_counter() - t0
        if checkpoint is not None:
            write_pickle(checkpoint, state)
        bar.set_postfix(S=f"{fs[k]:.3f}", best=f"{state['best_f']:.3f}", sigma=f"{es.sigma:.3f}")
        bar.update(1)
    bar.close()
    state["mean_x"] = np.asarray(es.result.xfavorite).copy()
    return state


def trial_scores(reference: Sequence[Trajectory], trials: Sequence[Trajectory]
                 ) -> list[dict[str, float]]:
    """Every trial scored as a whole group against the pooled ``reference``."""
    scorer = Scorer(reference)
    return [scorer.score(t, focal=None) for t in trials]


def calibrate(trials: Sequence[Trajectory], holdout: Sequence[int], generations: int = 40,
              popsize: int = 16, seed: int = 0, minutes: float = 5.0, replicas: int = 4,
              checkpoint: Path | None = None, base: FishParams | None = None,
              eval_trials: int = 10, eval_minutes: float = 30.0,
              progress: bool = True) -> dict[str, Any]:
    """Fit on the trials not in ``holdout`` (0-based indices); score on the held-out ones.

    Returns the JSON-ready record: parameters, run settings and scores (mean and s.d.
    over ``eval_trials`` synthetic trials of ``eval_minutes``, each scored against the
    pooled held-out trials, and against the pooled training trials).
    """
    t_start = time.perf_counter()
    hold = sorted(set(int(i) for i in holdout))
    train = [t for i, t in enumerate(trials) if i not in hold]
    test = [trials[i] for i in hold]
    if len(train) < 1 or len(test) < 1:
        raise ValueError("need at least one training and one held-out trial")
    arena = train[0].arena
    n_fish = train[0].n_agents
    obj = Objective(train, arena, n_fish, minutes, replicas, base or FishParams())
    state = run_cma(obj, generations, popsize, seed, checkpoint, progress=progress)
    # choose between the CMA mean and the best single evaluation on fresh, longer runs
    final_seed = seed + 10_000
    cands = {"mean": state["mean_x"], "best": state["best_x"]}
    check = {name: pooled_score(obj.scorer, obj.simulate(from_unit(x, obj.base), final_seed,
                                                         replicas=4, minutes=eval_minutes))
             for name, x in cands.items() if x is not None}
    chosen = max(check, key=lambda n: check[n]["S"])
    params = from_unit(cands[chosen], obj.base)
    n_frames = int(round(eval_minutes * 60 * FPS))
    synth = simulate(arena, n_fish, n_frames, seed + 20_000, params, eval_trials)
    held = trial_scores(test, synth)
    return {
        "model": "lure.fishmodel (burst-and-coast, after Calovi et al. 2018)",
        "model_version": MODEL_VERSION,
        "params": params.to_dict(),
        "calibration": {
            "train_trials": [t.name for t in train], "holdout_trials": [t.name for t in test],
            "generations": generations, "popsize": popsize, "seed": seed,
            "minutes_per_evaluation": minutes, "replicas_per_evaluation": replicas,
            "evaluations": state["gen"] * popsize, "cma_seconds": round(state["elapsed"], 1),
            "total_seconds": round(time.perf_counter() - t_start, 1),
            "chosen": chosen, "final_check_train_S": {k: v["S"] for k, v in check.items()},
            "history": state["history"],
        },
        "scores": {
            "protocol": (f"{eval_trials} synthetic trials of {n_fish} fish, {eval_minutes:g} "
                         "min, each scored as a whole group (focal=None) against the pooled "
                         "trials named; mean and s.d. over synthetic trials"),
            "holdout": summarise(held),
            "train": summarise(trial_scores(train, synth)),
            "real_train_vs_holdout": summarise(trial_scores(test, train)),
        },
    }
