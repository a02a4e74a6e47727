#!/usr/bin/env python
"""The paper's whole protocol: three cases x N runs, kinematic and physics, then the report.

    python scripts/reproduce.py [--preset quick|paper] [--out DIR] [--runs N] [--workers N]
        [--data PATH] [--sims kinematic physics] [--generations N] [--population N]
        [--steps N] [--seed S] [--no-report]

Cases: cmaes+mlp (MonoObj-MLP), nsga3+mlp (MultiObj-MLP), nsga3+esn (MultiObj-ESN); run k
of a case uses trial k and seed SEED + 1000 k, into DIR/<sim>/<case>/run_k. Resumable: a
run with result.json is skipped, one with checkpoint.pkl resumed. Then the figures of all
runs and the Control (lure.report.make_report) go to DIR/figures. paper (default): 10 runs,
population 60, 300 generations, 27,000 steps; quick (~10 min on 2 cores): 2 runs, the
kinematic quick preset and small physics runs (population 8, 6 generations, 600 steps).
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path

from tqdm.auto import tqdm

from lure.evolution import RunConfig, preset
from lure.io import load_trials
from lure.transfer import QUICK_PHYSICS, ensure_run

CASES = [("cmaes", "mlp"), ("nsga3", "mlp"), ("nsga3", "esn")]
SIMS = ("kinematic", "physics")
RUNS = {"quick": 2, "paper": 10}


def parse(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", choices=sorted(RUNS), default="paper")
    ap.add_argument("--out", type=Path, help="default runs/reproduce/<preset>")
    ap.add_argument("--runs", type=int, help="runs per case and simulation (paper 10, quick 2)")
    ap.add_argument("--workers", type=int, default=0, help="evaluation worker processes")
    ap.add_argument("--data", help="trials (default: the embedded synthetic data)")
    ap.add_argument("--sims", nargs="+", choices=SIMS, default=list(SIMS))
    ap.add_argument("--generations", type=int, help="override, both simulations")
    ap.add_argument("--population", type=int, help="override, both simulations")
    ap.add_argument("--steps", type=int, help="override, both simulations")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-report", action="store_true", help="only the runs")
    return ap.parse_args(argv)


def sizes(args: argparse.Namespace, physics: bool) -> dict[str, int]:
    """Population, generations and steps for one simulation, overrides applied."""
    out = dict(QUICK_PHYSICS) if physics and args.preset == "quick" else \
        preset(args.preset, physics)
    for k in out:
        if getattr(args, k) is not None:
            out[k] = getattr(args, k)
    return out


def jobs(args: argparse.Namespace, out: Path) -> list[tuple[RunConfig, Path]]:
    """Every run of the protocol, with its directory."""
    n = args.runs or RUNS[args.preset]
    todo = []
    for sim in args.sims:
        physics = sim == "physics"
        for algo, ctrl in CASES:
            for k in range(n):
                cfg = RunConfig(algo=algo, controller=ctrl, data=args.data or "default",
                                physics=physics, run=k, seed=args.seed,
                                **sizes(args, physics))
                todo.append((cfg, out / sim / cfg.case / f"run_{k}"))
    return todo


def _poll(bar: tqdm, name: str, cfg: RunConfig, log: Path, stop: threading.Event) -> None:
    """Show the current run's generation (from its log.csv) in the bar's postfix."""
    while not stop.wait(1.0):
        try:
            gen = max(0, sum(1 for _ in log.open()) - 1)
        except OSError:
            gen = 0
        bar.set_postfix_str(f"{name} gen {gen}/{cfg.generations}")


def run_all(todo: list[tuple[RunConfig, Path]], out: Path, trials: list, workers: int
            ) -> dict[str, int]:
    """Evolve (skip, resume) every run under one progress bar; counts of what was done."""
    done = {"evolved": 0, "resumed": 0, "skipped": 0}
    with tqdm(total=len(todo), unit="run", dynamic_ncols=True, desc="protocol") as bar:
        for cfg, where in todo:
            name = str(where.relative_to(out))
            bar.set_postfix_str(f"{name} gen 0/{cfg.generations}")
            stop = threading.Event()
            poller = threading.Thread(target=_poll, args=(bar, name, cfg, where / "log.csv",
                                                          stop), daemon=True)
            poller.start()
            try:
                result, what = ensure_run(cfg, where, trials, progress=False, workers=workers)
            finally:
                stop.set()
                poller.join()
            done[what] += 1
            bar.set_postfix_str(f"{name} {what} S={result['best_S']:.3f}")
            bar.update()
    return done


def report(out: Path, data: str | None) -> None:
    """Figures of every run and the Control into OUT/figures; prints a summary."""
    import numpy as np  # noqa: PLC0415

    from lure.report import make_report  # noqa: PLC0415 (matplotlib only here)

    rep = make_report([out], out / "figures", data)
    c = np.array([s["S"] for s in rep.control])
    print(f"Control (fish-only, leave one out, {len(c)} trials): S = {c.mean():.3f} ± "
          f"{c.std():.3f}")
    for case, runs in rep.runs.items():
        s = np.array([r.scores["S"] for r in runs])
        print(f"{case}: {len(s)} run(s), S = {s.mean():.3f} ± {s.std():.3f}")
    for f in rep.files:
        print(f)


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    out = args.out or Path("runs") / "reproduce" / args.preset
    if "physics" in args.sims:
        try:
            import lure.physics  # noqa: F401
        except ImportError as e:
            print(f"error: physics is not available: {e}", file=sys.stderr)
            return 2
    t0 = time.perf_counter()
    trials = load_trials(args.data or "default")
    done = run_all(jobs(args, out), out, trials, args.workers)
    print(", ".join(f"{v} {k}" for k, v in done.items())
          + f" in {time.perf_counter() - t0:.0f} s -> {out}")
    if not args.no_report:
        report(out, args.data)
    return 0


if __name__ == "__main__":
    sys.exit(main())
