#!/usr/bin/env python
"""Rescore a saved controller on any trials.

    python scripts/evaluate.py CONTROLLER [--data PATH] [--trials K ...] [--steps N]
        [--physics] [--json]

The robot replaces fish ``--focal`` of each chosen trial (default: every trial) and is
scored against DATA's pooled fish-only trials, as during evolution.
"""

from __future__ import annotations

import argparse
import json
import sys

from lure.controllers import Controller
from lure.evaluation import Evaluation
from lure.evolution import RunConfig, make_simulation
from lure.features import FEATURES
from lure.io import load_trials
from lure.score import Scorer, summarise
from lure.sim.base import make_scenario


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("controller", help="a best_controller.npz (or a run directory)")
    ap.add_argument("--data", default="default")
    ap.add_argument("--trials", type=int, nargs="+", help="0-based trial indices (default all)")
    ap.add_argument("--steps", type=int, help="frames per trial (default: whole trials)")
    ap.add_argument("--focal", type=int, default=0)
    ap.add_argument("--physics", action="store_true")
    ap.add_argument("--fish", choices=["replay", "model"], default="replay",
                    help="replay the recorded fish (the paper) or run the calibrated fish model "
                         "live, reacting to the robot (closed loop)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    path = args.controller
    if not path.endswith(".npz"):
        path = f"{path.rstrip('/')}/best_controller.npz"
    ctrl = Controller.load(path)
    trials = load_trials(args.data)
    chosen = args.trials if args.trials is not None else list(range(len(trials)))
    scorer = Scorer([t.fish_only() for t in trials])
    scenarios = [make_scenario(trials[k], args.focal, args.steps, index=k) for k in chosen]
    if scenarios[0].n_inputs != ctrl.spec.n_inputs:
        print(f"error: {path} expects {ctrl.spec.n_inputs} inputs "
              f"({(ctrl.spec.n_inputs - 7) // 5} other agents); {args.data} trials give "
              f"{scenarios[0].n_inputs}", file=sys.stderr)
        return 2
    sim = make_simulation(RunConfig(physics=args.physics, fish=args.fish), ctrl.limits)
    per_trial = []
    for k, sc in zip(chosen, scenarios, strict=True):
        ev = Evaluation(sim, ctrl.spec, [sc], scorer, ctrl.normalisation)
        per_trial.append({"trial": k, **ev(ctrl.genome[None]).row(0)})
    summary = summarise(per_trial)
    if args.json:
        print(json.dumps({"controller": path, "simulation": sim.name,
                          "mean": {k: v["mean"] for k, v in summary.items()},
                          "trials": per_trial}))
        return 0
    print(f"{path} in {sim.name} simulation, {len(chosen)} trials of {args.data}")
    print("trial " + "".join(f"{k:>8}" for k in (*FEATURES, "S")))
    for row in per_trial:
        print(f"{row['trial']:>5} " + "".join(f"{row[k]:8.3f}" for k in (*FEATURES, "S")))
    print("mean  " + "".join(f"{summary[k]['mean']:8.3f}" for k in (*FEATURES, "S")))
    print(f"S = {summary['S']['mean']:.4f} ± {summary['S']['sd']:.4f} (sd over trials)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
