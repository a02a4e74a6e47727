#!/usr/bin/env python
"""Evolve a neural controller for the robot lure (CMA-ES or NSGA-III).

    python scripts/evolve.py [--physics] --algo {cmaes,nsga3} --controller {mlp,esn}
        [--data PATH] [--preset {quick,paper}] [--generations N] [--population N]
        [--steps N] [--trials K ...] [--seed N] [--runs N] [--out DIR] [--resume]

The robot replaces one fish of a recorded trial (run k uses trial k, or the trials
given with --trials) and is scored with the biomimetic score S against the pooled
fish-only trials. With --runs N, run k goes to DIR/run_k with seed SEED + 1000 k.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from lure.evolution import PRESETS, RunConfig, evolve, preset
from lure.io import load_trials


def parse(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--physics", action="store_true",
                    help="evaluate in the MuJoCo physics simulation (robot + magnet + lure)")
    ap.add_argument("--algo", choices=["cmaes", "nsga3"], default="nsga3")
    ap.add_argument("--controller", choices=["mlp", "esn"], default="mlp")
    ap.add_argument("--data", default="default",
                    help="trials the robot is evolved in and scored against (default: the "
                         "embedded synthetic zebrafish data)")
    ap.add_argument("--preset", choices=sorted(PRESETS), default=None,
                    help="quick: a few minutes (kinematic: population 16, 12 generations, "
                         "2,700 steps; physics: 12, 10, 1,350); paper (default): population "
                         "60, 300 generations, 27,000 steps")
    ap.add_argument("--generations", type=int)
    ap.add_argument("--population", type=int)
    ap.add_argument("--steps", type=int, help="frames per evaluation (15 FPS)")
    ap.add_argument("--trials", type=int, nargs="+", help="0-based trial indices; S is averaged")
    ap.add_argument("--focal", type=int, default=0, help="the fish the robot replaces")
    ap.add_argument("--fish", choices=["replay", "model"], default="replay",
                    help="replay the recorded fish (the paper) or run the calibrated fish model "
                         "live, reacting to the robot (closed loop)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--runs", type=int, default=1, help="independent runs (paper: 10)")
    ap.add_argument("--out", type=Path, help="run directory (default runs/<case>/seed<seed>)")
    ap.add_argument("--resume", action="store_true", help="continue a killed run in --out")
    ap.add_argument("--workers", type=int, default=0,
                    help="evaluate each generation on N local worker processes")
    ap.add_argument("--scheduler", help="evaluate on a Dask cluster: a scheduler address "
                    "(tcp://host:8786) or 'local' to start a LocalCluster of --workers workers "
                    "(needs the dask extra)")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    if args.physics:
        try:
            import lure.physics  # noqa: F401
        except ImportError as e:
            print(f"error: --physics is not available: {e}", file=sys.stderr)
            return 2
    sizes = preset(args.preset or "paper", args.physics)
    for k in sizes:
        if getattr(args, k) is not None:
            sizes[k] = getattr(args, k)
    if sizes["population"] < 2 or sizes["generations"] < 1 or sizes["steps"] < 3:
        print("error: need population >= 2, generations >= 1, steps >= 3", file=sys.stderr)
        return 2
    trials = load_trials(args.data)
    results = []
    for run in range(args.runs):
        cfg = RunConfig(algo=args.algo, controller=args.controller, data=str(args.data),
                        physics=args.physics, trials=args.trials, run=run, seed=args.seed,
                        focal=args.focal, fish=args.fish, **sizes)
        out = args.out or Path("runs") / cfg.case / f"seed{args.seed}"
        if args.runs > 1:
            out = out / f"run_{run:02d}"
        result = evolve(cfg, out, resume=args.resume, progress=not args.quiet, trials=trials,
                        workers=args.workers, scheduler=args.scheduler)
        results.append(result)
        print(f"{cfg.case} run {run}: best S = {result['best_S']:.4f}  "
              + "  ".join(f"{k}={result[k]:.3f}" for k in "DLAPW") + f"  -> {out}")
    if args.runs > 1:
        print(json.dumps({"best_S": [r["best_S"] for r in results]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
