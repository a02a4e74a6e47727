#!/usr/bin/env python
"""Render an overhead video of the tank like the rig's camera (500 x 500 px, 15 FPS).

    python scripts/render.py (RUN_DIR | CONTROLLER --data PATH | --replay PATH)
        [--trial K] [--seconds N] [--trails] [--physics] [--out renders/NAME.mp4]

- RUN_DIR: re-simulate the run's best controller with the run's config (its data,
  trial, focal fish, kinematic or physics simulation);
- CONTROLLER --data PATH: a best_controller.npz in trial K of PATH (kinematic, or
  ``--physics``);
- --replay PATH: the recorded trial as it is: fish as fish, a robot as the lure.

Headless: MUJOCO_GL=egl unless set; when EGL fails and OSMesa works, the script runs
itself again with MUJOCO_GL=osmesa.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

# ruff: noqa: E402
from lure.render import Clip, GLBackendError, clip_from_trajectory, controller_clip, render_video

REEXEC = "LURE_RENDER_REEXEC"


def _pick(trials: list, k: int, source: str):
    if not 0 <= k < len(trials):
        raise ValueError(f"trial {k} out of range: {source} has {len(trials)} trials (0-based)")
    return trials[k]


def _frames(seconds: float, fps: float, n_frames: int) -> int:
    return n_frames if seconds <= 0 else min(n_frames, max(3, int(round(seconds * fps))))


def run_clip(run_dir: Path, trial: int | None, seconds: float) -> Clip:
    """The best controller of a run, re-simulated with the run's configuration."""
    from lure.controllers import Controller
    from lure.evolution import RunConfig, make_simulation
    from lure.io import load_trials
    config = RunConfig.from_dict(json.loads((run_dir / "config.json").read_text()))
    ctrl = Controller.load(run_dir / "best_controller.npz")
    trials = load_trials(config.data)
    k = trial if trial is not None else (config.trials or [config.run % len(trials)])[0]
    t = _pick(trials, k, config.data)
    sim = make_simulation(config, ctrl.limits)
    try:
        clip = controller_clip(ctrl, t, config.focal, _frames(seconds, t.fps, t.n_frames), sim)
    finally:
        getattr(sim, "close", lambda: None)()
    return _named(clip, f"{run_dir.parent.name}-{run_dir.name}-trial{k}")


def controller_file_clip(path: Path, data: str, trial: int, seconds: float, focal: int,
                         physics: bool) -> Clip:
    from lure.controllers import Controller
    from lure.evolution import RunConfig, make_simulation
    from lure.io import load_trials
    ctrl = Controller.load(path)
    t = _pick(load_trials(data), trial, data)
    sim = make_simulation(RunConfig(physics=physics), ctrl.limits)
    try:
        clip = controller_clip(ctrl, t, focal, _frames(seconds, t.fps, t.n_frames), sim)
    finally:
        getattr(sim, "close", lambda: None)()
    return _named(clip, f"{path.stem}-trial{trial}")


def replay_clip(path: str, trial: int, seconds: float) -> Clip:
    from lure.io import load_trials
    t = _pick(load_trials(path), trial, path)
    clip = clip_from_trajectory(t.frames(0, _frames(seconds, t.fps, t.n_frames)))
    return _named(clip, f"{Path(path).stem or 'replay'}-trial{trial}")


def _named(clip: Clip, name: str) -> Clip:
    from dataclasses import replace
    return replace(clip, name=name)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("source", nargs="?", help="a run directory or a best_controller.npz")
    ap.add_argument("--data", help="trials for CONTROLLER (a file, folder or 'default')")
    ap.add_argument("--replay", help="replay recorded trials (a file, folder or 'default')")
    ap.add_argument("--trial", type=int, help="0-based trial (default: the run's, else 0)")
    ap.add_argument("--seconds", type=float, default=60.0, help="length (<= 0: whole trial)")
    ap.add_argument("--focal", type=int, default=0, help="fish the robot replaces (CONTROLLER)")
    ap.add_argument("--physics", action="store_true", help="simulate CONTROLLER in MuJoCo")
    ap.add_argument("--trails", action="store_true", help="draw the last 2 s of each path")
    ap.add_argument("--out", help="output .mp4 (default renders/NAME.mp4)")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    if (args.source is None) == (args.replay is None):
        ap.error("give a RUN_DIR or CONTROLLER, or --replay PATH")
    try:
        if args.replay:
            clip = replay_clip(args.replay, args.trial or 0, args.seconds)
        elif Path(args.source).is_dir():
            clip = run_clip(Path(args.source), args.trial, args.seconds)
        else:
            if not args.data:
                ap.error("CONTROLLER needs --data PATH")
            clip = controller_file_clip(Path(args.source), args.data, args.trial or 0,
                                        args.seconds, args.focal, args.physics)
        out = Path(args.out or f"renders/{clip.name}.mp4")
        done = render_video(clip, out, trails=2.0 if args.trails else 0.0,
                            progress=not args.quiet)
    except GLBackendError as e:
        if e.fallback and not os.environ.get(REEXEC):
            print(f"{e}\nrunning again with MUJOCO_GL={e.fallback}", file=sys.stderr)
            env = {**os.environ, "MUJOCO_GL": e.fallback, REEXEC: "1"}
            env.pop("PYOPENGL_PLATFORM", None)
            os.execve(sys.executable, [sys.executable, *sys.argv], env)
        print(f"error: {e}", file=sys.stderr)
        return 3
    except (ValueError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{done.path}: {done.frames} frames ({done.frames / clip.fps:.1f} s at "
          f"{clip.fps:g} FPS), rendered at {done.fps:.0f} FPS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
