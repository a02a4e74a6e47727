"""Executors: process pool and Dask give the serial result, even when a worker dies."""

import os
import signal
import threading
import time

import numpy as np
import pytest

from lure import SquareArena
from lure.distributed import ExecutorEvaluation, Recipe, start_dask
from lure.evolution import RunConfig, build_evaluation, evolve

from .test_kinematic import random_trial


@pytest.fixture(scope="module")
def trials():
    return [random_trial(SquareArena(), 8000, seed=s) for s in range(3)]


def cfg(**kw):
    base = dict(algo="nsga3", controller="esn", data="synthetic", population=8, generations=2,
                steps=2000, seed=5)
    return RunConfig(**{**base, **kw})


def genomes(evaluation, n=8):
    return np.random.default_rng(0).normal(0, 1, (n, evaluation.spec.n_params))


def test_process_pool_equals_serial(trials):
    serial, _ = build_evaluation(cfg(), trials)
    g = genomes(serial)
    expect = serial(g)
    par = ExecutorEvaluation(build_evaluation(cfg(), trials)[0], Recipe(cfg().to_dict(), trials),
                             workers=2, chunks=3)
    try:
        got = par(g)
    finally:
        par.close()
    np.testing.assert_array_equal(got.S, expect.S)
    np.testing.assert_array_equal(got.features, expect.features)
    assert par.evaluations == 8


def test_killed_pool_worker_is_replaced(trials):
    long = cfg(steps=8000)
    serial, _ = build_evaluation(long, trials)
    g = genomes(serial, 8)
    expect = serial(g)
    par = ExecutorEvaluation(build_evaluation(long, trials)[0], Recipe(long.to_dict(), trials),
                             workers=2, chunks=8)
    try:
        par(g[:2])  # warm up: workers started and installed
        victim = next(iter(par.executor._processes))
        old_pool = par.executor

        def kill_mid_generation() -> None:  # while 1-7 of the 8 chunks are still unfinished
            pending = old_pool._pending_work_items
            deadline = time.monotonic() + 60
            while not 0 < len(pending) < 8 and time.monotonic() < deadline:
                time.sleep(0.0005)
            os.kill(victim, signal.SIGKILL)

        killer = threading.Thread(target=kill_mid_generation)
        killer.start()
        got = par(g)
        killer.join()
        assert par.executor is not old_pool  # the broken pool was replaced
    finally:
        par.close()
    np.testing.assert_array_equal(got.S, expect.S)


def test_runs_are_identical_across_executors(tmp_path, trials):
    a = evolve(cfg(algo="cmaes", controller="mlp"), tmp_path / "serial", progress=False,
               trials=trials)
    b = evolve(cfg(algo="cmaes", controller="mlp"), tmp_path / "pool", progress=False,
               trials=trials, workers=2)
    assert a["best_S"] == b["best_S"]
    ga = np.load(tmp_path / "serial" / "best_controller.npz")["genome"]
    gb = np.load(tmp_path / "pool" / "best_controller.npz")["genome"]
    np.testing.assert_array_equal(ga, gb)


@pytest.fixture(scope="module")
def client():
    pytest.importorskip("distributed")
    c = start_dask("local", workers=2)
    yield c
    cluster = c.cluster
    c.close()
    cluster.close()


def test_local_cluster_equals_serial(trials, client, tmp_path):
    serial, _ = build_evaluation(cfg(), trials)
    g = genomes(serial)
    par = ExecutorEvaluation(build_evaluation(cfg(), trials)[0], Recipe(cfg().to_dict(), trials),
                             client=client, workers=2)
    got = par(g)
    np.testing.assert_array_equal(got.S, serial(g).S)
    a = evolve(cfg(algo="cmaes", controller="mlp"), tmp_path / "serial", progress=False,
               trials=trials)
    b = evolve(cfg(algo="cmaes", controller="mlp"), tmp_path / "dask", progress=False,
               trials=trials, scheduler=client.scheduler.address)
    assert a["best_S"] == b["best_S"]


def test_dask_worker_killed_mid_generation(trials, client):
    long = cfg(steps=8000)
    serial, _ = build_evaluation(long, trials)
    g = genomes(serial, 8)
    expect = serial(g)
    par = ExecutorEvaluation(build_evaluation(long, trials)[0], Recipe(long.to_dict(), trials),
                             client=client, workers=2, chunks=8)
    par(g[:2])
    pids = client.run(os.getpid)
    result = {}
    worker = threading.Thread(target=lambda: result.setdefault("scores", par(g)))
    worker.start()
    deadline = time.time() + 30
    while time.time() < deadline and not any(client.processing().values()):
        time.sleep(0.02)
    victim = next(w for w, tasks in client.processing().items() if tasks)
    os.kill(pids[victim], signal.SIGKILL)  # the worker dies mid-task; its nanny restarts it
    worker.join(120)
    np.testing.assert_array_equal(result["scores"].S, expect.S)
