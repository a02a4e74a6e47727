#!/usr/bin/env python
"""Benchmarks of the project's hot paths (not timed tests).

    python scripts/bench.py [--json] [--only NAME ...] [--repeat N]

- kinematic: the fused kinematic rollout of a population of 60 MLPs over a 30-minute
  trial (27,000 frames), in robot-steps per second (one robot-step = one agent
  advanced one frame with its controller), plus the whole evaluation with scoring;
- physics: the closed-loop MuJoCo evaluation against the raw engine (a pure rollout of
  the same model with precomputed controls), in physics steps per second, the time of a
  30-minute episode and the projected time of the paper's protocol;
- render: overhead-camera video rendering + encoding frames per second;
- dask: physics evaluation on 1 and 2 local single-threaded Dask workers: throughput,
  speed-up, the overhead per generation of distributing, and the paper's protocol
  projected on N workers;
- paper protocol projections from those figures.
Every figure is the best of ``--repeat`` timings. On a virtual machine the hypervisor
may take CPU time from the guest ("steal", from ``/proc/stat``); the ``*_host_steal*``
keys give its share of the machine during the timings, so a slow figure can be read.
``--json`` prints one flat object.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

PAPER = {"population": 60, "generations": 300, "steps": 27000, "runs": 10, "cases": 3}


def host_counters() -> np.ndarray | None:
    """Linux's whole-machine CPU counters (user .. steal), or None elsewhere."""
    try:
        with open("/proc/stat") as f:
            return np.array(f.readline().split()[1:9], dtype=float)
    except OSError:
        return None


def steal_fraction(before: np.ndarray | None, after: np.ndarray | None) -> float:
    """Share of the machine's CPU time the hypervisor took between two readings."""
    if before is None or after is None:
        return float("nan")
    d = after - before
    return float(d[7] / d.sum()) if d.sum() > 0 else float("nan")


def timed(fn, repeat: int) -> tuple[float, float]:
    """Best wall time of ``repeat`` calls after a warm-up (numba compilation, caches),
    and the share of the machine's CPU the hypervisor stole during that best call."""
    fn()
    best, steal = float("inf"), float("nan")
    for _ in range(repeat):
        before = host_counters()
        t0 = time.perf_counter()
        fn()
        t = time.perf_counter() - t0
        if t < best:
            best, steal = t, steal_fraction(before, host_counters())
    return best, steal


def best_time(fn, repeat: int) -> float:
    return timed(fn, repeat)[0]


def bench_kinematic(repeat: int) -> dict[str, float]:
    from lure.controllers import ControllerSpec
    from lure.datasets import default
    from lure.evaluation import Evaluation
    from lure.score import Scorer
    from lure.sim import KinematicSimulation, make_scenario
    from lure.sim.base import default_normalisation

    trials = default()
    sc = make_scenario(trials[0], 0)
    sim = KinematicSimulation()
    out: dict[str, float] = {}
    for kind in ("mlp", "esn"):
        spec = ControllerSpec(kind, sc.n_inputs)
        norm = default_normalisation(sc.trial, sim.limits)
        genomes = np.random.default_rng(0).normal(0, 0.3, (PAPER["population"], spec.n_params))
        t, steal = timed(lambda: sim.rollout(spec, genomes, sc, norm), repeat)  # noqa: B023
        steps = genomes.shape[0] * (sc.n_frames - 1)
        key = "kinematic_robot_steps_per_s" if kind == "mlp" else "kinematic_esn_robot_steps_per_s"
        out[key] = steps / t
        if kind == "mlp":
            out["kinematic_host_steal"] = steal
        if kind == "mlp":
            ev = Evaluation(sim, spec, [sc], Scorer(trials), norm)
            te = best_time(lambda: ev(genomes), repeat)  # noqa: B023
            out["kinematic_eval_robot_steps_per_s"] = steps / te
            out["kinematic_generation_s"] = te
            gens = PAPER["generations"]
            out["paper_run_kinematic_min"] = te * gens / 60
            out["paper_protocol_kinematic_h"] = te * gens * PAPER["runs"] * PAPER["cases"] / 3600
    return out


def bench_physics(repeat: int, population: int = 16, frames: int = 300) -> dict[str, float]:
    """Closed-loop physics evaluation against a pure rollout of the same model.

    Both advance ``population`` robots ``frames`` camera frames (16 MuJoCo steps each) in
    the same scene; the engine figure is one ``mujoco.rollout`` call with precomputed
    controls (here the commands the closed loop produced), the evaluation figure includes
    perception, controllers and scoring between frames.
    """
    from lure.controllers import ControllerSpec
    from lure.datasets import default
    from lure.evaluation import Evaluation
    from lure.physics import PhysicsSimulation
    from lure.score import Scorer
    from lure.sim import make_scenario
    from lure.sim.base import default_normalisation

    trials = default()
    sc = make_scenario(trials[0], 0, frames)
    sim = PhysicsSimulation()
    spec = ControllerSpec("mlp", sc.n_inputs)
    norm = default_normalisation(sc.trial, sim.limits)
    genomes = np.random.default_rng(0).normal(0, 0.3, (population, spec.n_params))
    ev = Evaluation(sim, spec, [sc], Scorer(trials), norm)
    t_eval = best_time(lambda: ev(genomes), repeat)
    paths = ev.paths(genomes)
    moved = np.diff(paths, axis=1)
    commands = np.stack([np.hypot(moved[..., 0], moved[..., 1]) * 15,
                         np.diff(np.unwrap(sim.last["heading"], axis=1), axis=1) * 15], -1)
    t_engine = best_time(lambda: sim.drive(sc, commands), repeat)
    sim.close()
    steps = population * (frames - 1) * sim.params.substeps
    episode_s = t_eval / population * (27000 / frames)
    return {
        "physics_steps_per_s": steps / t_eval,
        "engine_steps_per_s": steps / t_engine,
        "physics_vs_engine": t_engine / t_eval,
        "physics_ms_per_episode": 1000 * episode_s,
        "paper_protocol_physics_h": episode_s * PAPER["population"] * PAPER["generations"]
        * PAPER["runs"] * PAPER["cases"] / 3600,
    }


def bench_render(repeat: int) -> dict[str, float]:
    """Overhead-camera video: MuJoCo offscreen rendering + mp4 encoding, 500 x 500."""
    from lure.render import render_benchmark

    fps = max(render_benchmark(seconds=20.0) for _ in range(max(1, repeat // 2)))
    return {"render_fps": fps, "render_30min_video_min": 27000 / fps / 60}


def bench_dask(repeat: int, population: int = 60, frames: int = 150) -> dict[str, float]:
    """Physics evaluation on Dask LocalClusters of 1 and 2 single-threaded workers.

    Throughput is individuals evaluated per second in whole generations (after the
    workers have installed the evaluation). The two clusters are timed in alternation,
    best of ``repeat`` each, so both see the same host; the share of CPU time the
    hypervisor stole (``/proc/stat``) during the best generation of each is reported
    beside the speed-up: on a virtual machine it bounds what two workers can gain.
    ``dask_speedup_2_workers_cpu_time`` is the same ratio in the workers' CPU time, which
    the hypervisor's steal does not inflate: the speed-up two whole cores would give.
    The overhead is the 1-worker generation time minus the same evaluation in-process
    on one thread (physics and numba).
    """
    import numba

    from lure.distributed import ExecutorEvaluation, Recipe, start_dask
    from lure.evolution import RunConfig, build_evaluation
    from lure.io import load_trials

    trials = load_trials("default")
    cfg = RunConfig(physics=True, population=population, steps=frames, seed=0,
                    physics_options={"threads": 1})
    local, spec = build_evaluation(cfg, trials)
    genomes = np.random.default_rng(0).normal(0, 1, (population, spec.n_params))
    threads = numba.get_num_threads()
    numba.set_num_threads(1)  # as on a worker
    t_serial = best_time(lambda: local(genomes), max(1, repeat // 2))
    numba.set_num_threads(threads)
    evs = {}
    for workers in (1, 2):
        evs[workers] = ExecutorEvaluation(local, Recipe(cfg.to_dict(), trials),
                                          client=start_dask("local", workers), workers=workers,
                                          owns_client=True)
        evs[workers](genomes)  # warm-up: plugin installed, kernels loaded
    times: dict[int, list[float]] = {1: [], 2: []}
    steal: dict[int, list[float]] = {1: [], 2: []}
    busiest: dict[int, list[float]] = {1: [], 2: []}  # CPU seconds of the busiest worker
    for _ in range(repeat):
        for workers, ev in evs.items():
            before, cpu0 = host_counters(), ev.client.run(time.process_time)
            t0 = time.perf_counter()
            ev(genomes)
            times[workers].append(time.perf_counter() - t0)
            cpu1 = ev.client.run(time.process_time)
            steal[workers].append(steal_fraction(before, host_counters()))
            busiest[workers].append(max(cpu1[w] - cpu0[w] for w in cpu0))
    for ev in evs.values():
        ev.close()
    best = {w: min(t) for w, t in times.items()}
    out: dict[str, float] = {f"dask_{w}_worker_individuals_per_s": population / best[w]
                             for w in best}
    out["dask_speedup_2_workers"] = best[1] / best[2]
    for w in (1, 2):  # during the best generation of each
        out[f"dask_host_steal_{w}_worker"] = steal[w][int(np.argmin(times[w]))]
    # what two whole cores would give: CPU time (which excludes stolen time) of the
    # 1-worker generation over that of the busier of the two workers
    out["dask_speedup_2_workers_cpu_time"] = min(busiest[1]) / min(busiest[2])
    out["dask_overhead_per_generation_s"] = best[1] - t_serial
    per_ind_episode = best[2] * 2 / population * (27000 / frames)  # one worker-second each
    protocol = PAPER["population"] * PAPER["generations"] * PAPER["runs"] * PAPER["cases"]
    for n in (2, 16, 64, 256):
        eff = out["dask_speedup_2_workers"] / 2  # parallel efficiency measured at 2 workers
        out[f"paper_protocol_physics_h_on_{n}_workers"] = protocol * per_ind_episode / (n * eff) \
            / 3600
    return out


BENCHES = {"kinematic": bench_kinematic, "physics": bench_physics, "render": bench_render,
           "dask": bench_dask}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true", help="print one flat JSON object")
    ap.add_argument("--only", nargs="+", choices=sorted(BENCHES), help="run only these")
    ap.add_argument("--repeat", type=int, default=5, help="timed repetitions (best is kept)")
    args = ap.parse_args(argv)
    results: dict[str, float] = {}
    for name in args.only or list(BENCHES):
        r = BENCHES[name](args.repeat)
        results.update(r)
        if not args.json:
            for k, v in r.items():
                print(f"{k:<40} {v:>16,.3f}")
    if args.json:
        print(json.dumps(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
