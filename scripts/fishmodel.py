#!/usr/bin/env python
"""Generate synthetic zebrafish trials with the burst-and-coast model, or recalibrate it.

    python scripts/fishmodel.py generate --arena {square,ring} --fish N --trials K \\
        --minutes M --seed S --out DIR [--params data/fish_params.json]
    python scripts/fishmodel.py calibrate [--data DIR] [--holdout 6,7] [--generations G] \\
        [--popsize P] [--seed S] [--minutes M] [--out data/fish_params.json]

``generate`` writes DIR/trial_01.csv, ... in the project's CSV format (``lure.load`` and
``scripts/score.py`` read them). ``ring`` is the papaspyros2019 corridor stored in
``data/ring_arena.json``. ``calibrate`` fits the model to fish-only trials by CMA-ES on
the biomimetic score, checkpointing after every generation (rerun the same command to
resume), and writes the parameters, the command and the scores atomically.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

from lure.arena import SquareArena, arena_from_dict
from lure.atomic import write_json
from lure.fishmodel import calibrated, load_params, simulate
from lure.fishmodel.params import PARAMS_PATH, RING_PATH

REPO = Path(__file__).resolve().parents[1]


def _default_data() -> str:
    try:
        from lure.fetch import dataset_path
        got = dataset_path("papaspyros2019")
        if got is not None:
            return str(got / "fish_only")
    except ImportError:
        pass
    return str((REPO / ".." / "shared" / "data" / "papaspyros2019" / "fish_only").resolve())


def cmd_generate(args: argparse.Namespace) -> int:
    if args.arena == "square":
        arena = SquareArena(size=args.size)
    else:
        if not RING_PATH.exists():
            sys.exit(f"{RING_PATH} is missing; run 'scripts/fishmodel.py calibrate' first")
        arena = arena_from_dict(json.loads(RING_PATH.read_text()))
    params = load_params(args.params) if args.params else calibrated()
    from lure.io import save
    t0 = time.perf_counter()
    n_frames = int(round(args.minutes * 60 * args.fps))
    trials = simulate(arena, args.fish, n_frames, args.seed, params, args.trials, fps=args.fps)
    t_sim = time.perf_counter() - t0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for k, traj in enumerate(trials, 1):
        save(traj, out / f"trial_{k:02d}.csv")
    print(f"{len(trials)} trials of {args.fish} fish x {n_frames} frames ({args.arena}) -> "
          f"{out}/ (simulated in {t_sim:.1f} s, total {time.perf_counter() - t0:.1f} s)")
    return 0


def cmd_calibrate(args: argparse.Namespace, argv: list[str]) -> int:
    from lure.fishmodel.calibrate import calibrate
    from lure.io import load_trials

    trials = load_trials(args.data, max_gap=args.max_gap)
    holdout = [int(s) - 1 for s in args.holdout.split(",") if s.strip()]
    if any(not 0 <= i < len(trials) for i in holdout):
        sys.exit(f"--holdout {args.holdout}: trial numbers must be within 1..{len(trials)}")
    arena = trials[0].arena
    if arena is None:
        sys.exit(f"{args.data}: the trials have no arena")
    write_json(args.arena_out, {
        **arena.to_dict(), "source": f"fitted to the fish positions of {args.data} by lure.io",
        "command": "python scripts/fishmodel.py " + shlex.join(argv)})
    out = Path(args.out)
    ckpt = out.with_name(out.name + ".ckpt")
    if args.fresh:
        ckpt.unlink(missing_ok=True)
    base = load_params(args.start) if args.start else None
    record = calibrate(trials, holdout, args.generations, args.popsize, args.seed, args.minutes,
                       args.replicas, ckpt, base, progress=not args.quiet)
    record["command"] = "python scripts/fishmodel.py " + shlex.join(argv)
    record["data"] = args.data
    write_json(out, record)
    ckpt.unlink(missing_ok=True)
    h = record["scores"]["holdout"]
    print(f"wrote {out} ({record['calibration']['total_seconds']:.0f} s)")
    print("held-out: " + "  ".join(f"{k} {h[k]['mean']:.3f}±{h[k]['sd']:.3f}" for k in h))
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("generate", help="write synthetic trials as CSV files")
    g.add_argument("--arena", choices=["square", "ring"], default="square")
    g.add_argument("--size", type=float, default=1.0, help="square tank side (m)")
    g.add_argument("--fish", type=int, default=5)
    g.add_argument("--trials", type=int, default=10)
    g.add_argument("--minutes", type=float, default=30.0)
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--fps", type=float, default=15.0)
    g.add_argument("--params", help="parameter JSON (default: data/fish_params.json)")
    g.add_argument("--out", required=True, help="output folder")
    c = sub.add_parser("calibrate", help="fit the parameters to real fish-only trials")
    c.add_argument("--data", default=_default_data(), help="fish-only trials (folder)")
    c.add_argument("--holdout", default="6,7", help="trial numbers (1-based) kept out of the fit")
    c.add_argument("--generations", type=int, default=300)
    c.add_argument("--popsize", type=int, default=16)
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--minutes", type=float, default=5.0, help="simulated minutes per replica")
    c.add_argument("--replicas", type=int, default=4, help="replicas per evaluation")
    c.add_argument("--max-gap", type=int, default=7)
    c.add_argument("--start", help="parameter JSON to start from (default: built-in defaults)")
    c.add_argument("--out", default=str(PARAMS_PATH))
    c.add_argument("--arena-out", default=str(RING_PATH))
    c.add_argument("--fresh", action="store_true", help="ignore an existing checkpoint")
    c.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    return cmd_generate(args) if args.cmd == "generate" else cmd_calibrate(args, argv)


if __name__ == "__main__":
    sys.exit(main())
