#!/usr/bin/env python
"""Transfer table: controllers scored in the simulation they were not evolved in.

    python scripts/transfer.py [--preset quick|paper] [--runs DIR...] [--data PATH]
        [--out renders/transfer] [--draws N] [--steps N] [--seed S]

Each controller (a run directory; --runs takes run directories or folders of them) is
rescored on its own trial in the kinematic simulation, in nominal MuJoCo physics and in
domain-randomised physics (N draws), each with the recorded fish replayed and with live
reactive model fish. Without --runs, one kinematic and one physics Sim-MultiObj-MLP run
are evolved first into OUT/runs/ (resumable; quick: the kinematic quick preset and a
smaller physics run). Writes OUT/transfer.csv, OUT/transfer.md and OUT/transfer.png/.pdf.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from lure.evolution import RunConfig, preset
from lure.io import load_trials
from lure.report import find_runs
from lure.transfer import (
    CONDITIONS,
    QUICK_PHYSICS,
    ensure_run,
    markdown_table,
    transfer_figure,
    transfer_table,
    write_csv,
    write_markdown,
)

DEFAULTS = {"quick": {"draws": 4, "steps": 600}, "paper": {"draws": 16, "steps": None}}


def parse(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", choices=sorted(DEFAULTS), default="quick",
                    help="quick (default, minutes): 600 evaluation frames, 4 draws; paper: "
                         "each run's own steps, 16 draws (and paper-size runs if evolving)")
    ap.add_argument("--runs", type=Path, nargs="+", help="run directories or folders of them "
                    "(default: evolve one kinematic and one physics run into OUT/runs)")
    ap.add_argument("--data", help="trials (default: the runs' configured data)")
    ap.add_argument("--out", type=Path, default=Path("renders/transfer"))
    ap.add_argument("--draws", type=int, help="randomised draws / reactive-fish replicas")
    ap.add_argument("--steps", type=int, help="evaluation frames (0: each run's own steps)")
    ap.add_argument("--conditions", nargs="+", choices=list(CONDITIONS),
                    help="evaluation conditions (default all)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the draws and model fish")
    ap.add_argument("--workers", type=int, default=0, help="evolution worker processes")
    return ap.parse_args(argv)


def evolve_controllers(args: argparse.Namespace, trials: list) -> dict[str, Path]:
    """One kinematic and one physics Sim-MultiObj-MLP run in OUT/runs (skip or resume)."""
    runs = {}
    for physics in (False, True):
        sizes = preset(args.preset, physics)
        if physics and args.preset == "quick":
            sizes = dict(QUICK_PHYSICS)
        cfg = RunConfig(algo="nsga3", controller="mlp", data=args.data or "default",
                        physics=physics, seed=args.seed, **sizes)
        out = args.out / "runs" / cfg.case
        t0 = time.perf_counter()
        result, done = ensure_run(cfg, out, trials, progress=True, workers=args.workers)
        print(f"{cfg.case}: {done} ({time.perf_counter() - t0:.0f} s), best S = "
              f"{result['best_S']:.4f} -> {out}", file=sys.stderr)
        runs[cfg.case] = out
    return runs


def name_runs(dirs: list[Path]) -> dict[str, Path]:
    """Run directories by case, with the directory name when a case repeats."""
    cases = [json.loads((d / "config.json").read_text()).get("case", d.name) for d in dirs]
    return {(c if cases.count(c) == 1 else f"{c} ({d.name})"): d
            for c, d in zip(cases, dirs, strict=True)}


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    t0 = time.perf_counter()
    defaults = DEFAULTS[args.preset]
    draws = args.draws or defaults["draws"]
    steps = defaults["steps"] if args.steps is None else (args.steps or None)
    if args.runs:
        try:
            controllers = name_runs(find_runs(args.runs))
        except FileNotFoundError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        if not controllers:
            print("error: no run directories (with result.json) found", file=sys.stderr)
            return 2
        first = json.loads((next(iter(controllers.values())) / "config.json").read_text())
        trials = load_trials(args.data or first.get("data", "default"))
    else:
        trials = load_trials(args.data or "default")
        controllers = evolve_controllers(args, trials)

    def note(name: str, cond: str) -> None:
        print(f"  {name} in {cond} ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)

    rows = transfer_table(controllers, trials, args.conditions, steps, draws, args.seed,
                          progress=note)
    files = [write_csv(rows, args.out / "transfer.csv"),
             write_markdown(rows, args.out / "transfer.md"),
             *transfer_figure(rows, args.out)]
    print(markdown_table(rows))
    for f in files:
        print(f)
    print(f"done in {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
