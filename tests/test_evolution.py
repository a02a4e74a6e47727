"""Evolution runs: outputs, improvement, and resume equal to an uninterrupted run."""

import csv
import json

import numpy as np
import pytest

from lure import SquareArena
from lure.controllers import Controller
from lure.evaluation import Evaluation
from lure.evolution import RunConfig, evolve
from lure.optim import CMAES, NSGA3, make_optimiser
from lure.optim.nsga3 import mean_distance, reference_points

from .test_kinematic import random_trial


@pytest.fixture(scope="module")
def trials():
    return [random_trial(SquareArena(), 300, seed=s) for s in range(3)]


def config(**kw):
    base = dict(algo="nsga3", controller="mlp", data="synthetic", population=8, generations=4,
                steps=200, seed=3)
    return RunConfig(**{**base, **kw})


@pytest.mark.parametrize("algo,controller", [("cmaes", "mlp"), ("nsga3", "mlp"),
                                             ("nsga3", "esn")])
def test_run_directory(tmp_path, trials, algo, controller):
    res = evolve(config(algo=algo, controller=controller), tmp_path, progress=False,
                 trials=trials)
    assert 0 < res["best_S"] <= 1
    for name in ("config.json", "log.csv", "checkpoint.pkl", "best_controller.npz",
                 "result.json"):
        assert (tmp_path / name).exists(), name
    rows = list(csv.DictReader((tmp_path / "log.csv").open()))
    assert [int(r["generation"]) for r in rows] == [0, 1, 2, 3]
    assert {"best_S", "mean_S", "D", "L", "A", "P", "W", "evaluations", "seconds"} <= set(rows[0])
    saved = json.loads((tmp_path / "result.json").read_text())
    assert saved["best_S"] == pytest.approx(max(float(r["best_S"]) for r in rows))
    ctrl = Controller.load(tmp_path / "best_controller.npz")
    assert ctrl.spec.kind == controller


@pytest.mark.parametrize("algo", ["cmaes", "nsga3"])
def test_resume_equals_uninterrupted(tmp_path, trials, algo, monkeypatch):
    cfg = config(algo=algo, generations=5)
    whole = evolve(cfg, tmp_path / "whole", progress=False, trials=trials)

    calls = {"n": 0}
    real = Evaluation.__call__

    def dying(self, genomes):
        calls["n"] += 1
        if calls["n"] == 4:  # killed during generation 3
            raise KeyboardInterrupt
        return real(self, genomes)

    monkeypatch.setattr(Evaluation, "__call__", dying)
    with pytest.raises(KeyboardInterrupt):
        evolve(cfg, tmp_path / "killed", progress=False, trials=trials)
    monkeypatch.setattr(Evaluation, "__call__", real)
    assert not (tmp_path / "killed" / "result.json").exists()
    with pytest.raises(FileExistsError):
        evolve(cfg, tmp_path / "killed", progress=False, trials=trials)
    resumed = evolve(cfg, tmp_path / "killed", resume=True, progress=False, trials=trials)
    assert resumed["best_S"] == whole["best_S"]
    a = Controller.load(tmp_path / "whole" / "best_controller.npz").genome
    b = Controller.load(tmp_path / "killed" / "best_controller.npz").genome
    np.testing.assert_array_equal(a, b)
    log = list(csv.DictReader((tmp_path / "killed" / "log.csv").open()))
    assert [int(r["generation"]) for r in log] == list(range(5))


def test_resume_refuses_other_config(tmp_path, trials):
    evolve(config(generations=1), tmp_path, progress=False, trials=trials)
    with pytest.raises(ValueError, match="different configuration"):
        evolve(config(generations=2, seed=4), tmp_path, resume=True, progress=False,
               trials=trials)


def sphere_run(opt, gens=25):
    target = np.linspace(-1, 1, opt_dim := 10)
    first = None
    for _ in range(gens):
        g = opt.ask()
        f = -((g - target) ** 2).sum(axis=1)
        opt.tell(g, f, g[:, :3])
        first = f.max() if first is None else first
    assert opt_dim == 10
    return first, opt.best_fitness


@pytest.mark.parametrize("cls", [CMAES, NSGA3])
def test_optimisers_improve_a_generic_objective(cls):
    first, best = sphere_run(cls(10, 12, seed=1))
    assert best > first


def test_optimiser_is_deterministic():
    a, b = make_optimiser("nsga3", 10, 12, 5), make_optimiser("nsga3", 10, 12, 5)
    assert sphere_run(a, 5) == sphere_run(b, 5)
    with pytest.raises(ValueError, match="unknown algorithm"):
        make_optimiser("pso", 3, 4, 0)


def test_diversity_objectives():
    x = np.array([[0.0, 0.0], [3.0, 4.0], [0.0, 0.0]])
    np.testing.assert_allclose(mean_distance(x), [2.5, 5.0, 2.5])
    assert 1 < len(reference_points(60)) <= 60
