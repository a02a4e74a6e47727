"""One evolutionary run: config -> evaluation + optimiser -> run directory.

A run directory holds ``config.json``, ``log.csv`` (one row per generation),
``checkpoint.pkl`` (written atomically after every generation), ``best_controller.npz``
(a self-describing controller, see ``lure.controllers.spec``) and, at the end,
``result.json``. ``resume=True`` continues from the checkpoint and ends with exactly
the result an uninterrupted run with the same seed gives: every random draw comes from
state kept in the checkpoint, and evaluations are deterministic.
"""

from __future__ import annotations

import csv
import pickle
import time
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from .atomic import write_json, write_pickle
from .controllers import Controller, ControllerSpec
from .evaluation import Evaluation, scenarios_and_scorer
from .features import FEATURES
from .io import load_trials
from .limits import MotionLimits
from .optim import make_optimiser
from .sim.base import default_normalisation

PRESETS: dict[str, dict[str, int]] = {
    "quick": {"population": 24, "generations": 30, "steps": 5400},
    "paper": {"population": 60, "generations": 300, "steps": 27000},
}
# physics costs ~16 MuJoCo steps per frame: its quick preset is smaller to stay at minutes
PHYSICS_PRESETS: dict[str, dict[str, int]] = {
    "quick": {"population": 12, "generations": 10, "steps": 1350},
    "paper": PRESETS["paper"],
}


def preset(name: str, physics: bool = False) -> dict[str, int]:
    """Population, generations and steps of a named preset."""
    table = PHYSICS_PRESETS if physics else PRESETS
    if name not in table:
        raise ValueError(f"unknown preset {name!r}; expected one of {sorted(table)}")
    return dict(table[name])
CASES = {("cmaes", "mlp"): "Sim-MonoObj-MLP", ("nsga3", "mlp"): "Sim-MultiObj-MLP",
         ("nsga3", "esn"): "Sim-MultiObj-ESN", ("cmaes", "esn"): "Sim-MonoObj-ESN"}
LOG_COLUMNS = ["generation", "best_S", "mean_S", *FEATURES, "best_ever_S", "evaluations",
               "seconds"]


@dataclass
class RunConfig:
    """Everything that determines a run's result."""

    algo: str = "nsga3"
    controller: str = "mlp"
    data: str = "default"
    physics: bool = False
    population: int = 60
    generations: int = 300
    steps: int = 27000
    trials: list[int] | None = None  # None: run k uses trial k (mod the number of trials)
    run: int = 0
    seed: int = 0
    sigma0: float = 1.0  # genome space: weights are genes / sqrt(fan-in)
    focal: int = 0
    fish: str = "replay"  # or "model": the other agents react to the robot (closed loop)
    physics_options: dict[str, Any] = field(default_factory=dict)

    @property
    def case(self) -> str:
        sim = "Phys" if self.physics else "Sim"
        name = CASES.get((self.algo, self.controller), f"{self.algo}-{self.controller}") \
            .replace("Sim-", f"{sim}-")
        return name + ("-Reactive" if self.fish == "model" else "")

    @property
    def run_seed(self) -> int:
        return self.seed + 1000 * self.run

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RunConfig:
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names})


def make_simulation(config: RunConfig, limits: MotionLimits):
    """The simulation backend: kinematic, or MuJoCo physics with ``physics=True``; with
    ``fish="model"`` the other agents are live model fish reacting to the robot."""
    if config.fish not in ("replay", "model"):
        raise ValueError(f"unknown fish mode {config.fish!r}; expected 'replay' or 'model'")
    if config.physics:
        from .physics import PhysicsSimulation  # noqa: PLC0415 (mujoco only when asked)
        sim = PhysicsSimulation(limits=limits, **config.physics_options)
    else:
        from .sim import KinematicSimulation
        sim = KinematicSimulation(limits)
    if config.fish == "model":
        from .sim.reactive import ReactiveFish
        sim = ReactiveFish(sim, seed=config.run_seed)
    return sim


def build_evaluation(config: RunConfig, trials: list | None = None
                     ) -> tuple[Evaluation, ControllerSpec]:
    """The evaluation and controller architecture a config describes."""
    trials = trials if trials is not None else load_trials(config.data)
    limits = MotionLimits()
    chosen = config.trials if config.trials is not None else [config.run % len(trials)]
    bad = [k for k in chosen if not 0 <= k < len(trials)]
    if bad:
        raise ValueError(f"trial indices {bad} out of range: {config.data} has {len(trials)} "
                         "trials (0-based)")
    scenarios, scorer = scenarios_and_scorer(trials, chosen, config.focal, config.steps)
    spec = ControllerSpec(config.controller, scenarios[0].n_inputs,
                          reservoir_seed=config.run_seed)
    norm = default_normalisation(scenarios[0].trial, limits)
    return Evaluation(make_simulation(config, limits), spec, scenarios, scorer, norm), spec


def data_provenance(evaluation: Evaluation) -> list[dict[str, Any]]:
    """Where each scenario's trial came from (file, format, or the synthetic data's key)."""
    keep = ("source", "name", "format", "cache_key", "seed", "model_version")
    return [{k: v for k, v in s.trial.provenance.items() if k in keep}
            for s in evaluation.scenarios]


def _read_log(path: Path, upto: int) -> list[dict[str, str]]:
    if not path.exists():
        return []
    with path.open() as f:
        return [r for r in csv.DictReader(f) if int(r["generation"]) <= upto]


def _write_log(path: Path, rows: list[dict[str, Any]]) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, LOG_COLUMNS)
        w.writeheader()
        w.writerows(rows)


def parallel_evaluation(evaluation: Evaluation, config: RunConfig, trials: list,
                        workers: int = 0, scheduler: str | None = None):
    """``evaluation`` itself, or spread over a process pool (``workers``) or Dask
    (``scheduler``: an address, or ``"local"``)."""
    if not workers and not scheduler:
        return evaluation
    from .distributed import ExecutorEvaluation, Recipe, start_dask
    recipe = Recipe(config.to_dict(), list(trials))
    if scheduler:
        client = start_dask(scheduler, workers or 2)
        n = len(client.scheduler_info()["workers"]) or 1
        return ExecutorEvaluation(evaluation, recipe, client=client, workers=n, owns_client=True)
    return ExecutorEvaluation(evaluation, recipe, workers=workers)


def evolve(config: RunConfig, out: str | Path, resume: bool = False, progress: bool = True,
           trials: list | None = None, workers: int = 0, scheduler: str | None = None
           ) -> dict[str, Any]:
    """Run (or resume) one evolution into ``out``; returns the result dictionary.

    ``workers``/``scheduler`` spread each generation over a process pool or a Dask
    cluster; the result is the same as in-process.
    """
    trials = trials if trials is not None else load_trials(config.data)
    evaluation, spec = build_evaluation(config, trials)
    evaluation = parallel_evaluation(evaluation, config, trials, workers, scheduler)
    try:
        return _evolve(config, Path(out), evaluation, spec, resume, progress)
    finally:
        if hasattr(evaluation, "close"):
            evaluation.close()


def _evolve(config: RunConfig, out: Path, evaluation: Evaluation, spec: ControllerSpec,
            resume: bool, progress: bool) -> dict[str, Any]:
    ckpt_path, log_path = out / "checkpoint.pkl", out / "log.csv"
    start, elapsed, state = 0, 0.0, None
    if resume and ckpt_path.exists():
        with ckpt_path.open("rb") as f:
            state = pickle.load(f)
        saved = RunConfig.from_dict(state["config"])
        if {**saved.to_dict(), "generations": 0} != {**config.to_dict(), "generations": 0}:
            raise ValueError(f"{out}: --resume with a different configuration than the "
                             f"checkpoint's ({ckpt_path})")
        opt, start, elapsed = state["optimiser"], state["generation"] + 1, state["elapsed"]
        evaluation.evaluations = state["evaluations"]
        rows = _read_log(log_path, state["generation"])
    else:
        if (out / "result.json").exists() or ckpt_path.exists():
            raise FileExistsError(f"{out} already holds a run; use --resume or another --out")
        opt = make_optimiser(config.algo, spec.n_params, config.population, config.run_seed,
                             config.sigma0)
        rows = []
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "config.json", {**config.to_dict(), "case": config.case,
                                     "n_params": spec.n_params, "n_inputs": spec.n_inputs,
                                     "data_provenance": data_provenance(evaluation)})
    _write_log(log_path, rows)
    bar = tqdm(range(start, config.generations), initial=start, total=config.generations,
               desc=config.case, unit="gen", disable=not progress, dynamic_ncols=True)
    for gen in bar:
        t0 = time.perf_counter()
        genomes = opt.ask()
        scores = evaluation(genomes)
        opt.tell(genomes, scores.S, scores.features)
        i = int(np.argmax(scores.S))
        seconds = time.perf_counter() - t0
        elapsed += seconds
        row = {"generation": gen, "best_S": scores.S[i], "mean_S": float(scores.S.mean()),
               **dict(zip(FEATURES, scores.features[i], strict=True)),
               "best_ever_S": opt.best_fitness, "evaluations": evaluation.evaluations,
               "seconds": round(seconds, 3)}
        with log_path.open("a", newline="") as f:
            csv.DictWriter(f, LOG_COLUMNS).writerow(row)
        write_pickle(ckpt_path, {"config": config.to_dict(), "generation": gen,
                                 "optimiser": opt, "evaluations": evaluation.evaluations,
                                 "elapsed": elapsed})
        bar.set_postfix(best_S=f"{opt.best_fitness:.4f}", gen_S=f"{scores.S[i]:.4f}")
    bar.close()
    best = evaluation(opt.best_genome[None])
    controller = Controller(spec, opt.best_genome, evaluation.normalisation,
                            evaluation.simulation.limits, evaluation.scenarios[0].trial.fps,
                            info={"case": config.case, "config": config.to_dict(),
                                  "best_S": float(best.S[0])})
    controller.save(out / "best_controller.npz")
    result = {"case": config.case, "best_S": float(best.S[0]), **best.row(0),
              "generations": config.generations, "evaluations": evaluation.evaluations,
              "seconds": round(elapsed, 2), "controller": "best_controller.npz"}
    write_json(out / "result.json", result)
    return result
