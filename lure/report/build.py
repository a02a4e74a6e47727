"""``make_report``: run directories in, the paper's figures (PNG + PDF) out.

The Control case is the leave-one-out scores of the data's fish-only trials
(``Scorer.control``); the other cases are the run directories grouped by the case in
their ``result.json``. Robot trajectories come from re-simulating each run's best
controller on its configured trial(s) and steps (``runs.attach_trajectories``).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..features import FEATURES
from ..score import Scorer
from ..trajectory import Trajectory
from . import figures
from .runs import (
    CONTROL,
    Data,
    DataCache,
    Run,
    attach_trajectories,
    fish_only,
    group_by_case,
    load_runs,
)

FIGURES = ("scores", "distributions", "traces", "evolution")
MINUTE = 60.0  # s, the trajectory panel's duration


@dataclass
class Report:
    """What ``make_report`` computed, and the files it wrote."""

    runs: dict[str, list[Run]]
    control: list[dict[str, float]]
    files: list[Path]


def _control_data(cache: DataCache, runs: Sequence[Run]) -> list[Trajectory]:
    specs = list(dict.fromkeys(str(r.config.get("data", "default")) for r in runs)) or \
        ["default"]
    if cache.override is None and len(specs) > 1:
        warnings.warn(f"runs use different data {specs}; the Control uses {specs[0]!r} "
                      "(pass data= to choose)", stacklevel=3)
    return fish_only(cache.get(specs[0]))


def _robot_counts(scorer: Scorer, runs: Sequence[Run]) -> dict[str, np.ndarray] | None:
    trajs = [t for r in runs for t in (r.trajectories or [])]
    if not trajs:
        return None
    total = {k: np.zeros(scorer.bins.n_bins) for k in FEATURES}
    for t in trajs:
        for k, c in scorer.counts(t).items():
            total[k] += c
    return total


def _robot_xy(t: Trajectory) -> np.ndarray:
    return t.positions[:, t.robot_indices[0]]


def _best(runs: Sequence[Run]) -> Run | None:
    have = [r for r in runs if r.trajectories]
    return max(have, key=lambda r: r.scores["S"] if np.isfinite(r.scores["S"]) else -1.0) \
        if have else None


def _label(run: Run | None, t: Trajectory, n: int, agent: str) -> str:
    where = (t.name if t.name != "trajectory" else "trial 1") if run is None else run.path.name
    secs = min(n, t.n_frames) / t.fps
    s = "" if run is None else f", S={run.scores['S']:.3f}"
    return f"{agent}, {where}{s}, first {secs:.0f} s"


def make_report(run_dirs: Iterable[str | Path], out: str | Path = "renders/figures",
                data: Data | None = None) -> Report:
    """Load runs (directories, or folders searched for ``result.json``), write the figures.

    ``data`` (a path, ``"default"`` or a list of trials) replaces each run's configured
    data for the Control and the re-simulations.
    """
    out = Path(out)
    all_runs = load_runs(run_dirs)
    if not all_runs:
        raise FileNotFoundError("no run directories (with result.json) found")
    cache = DataCache(data)
    trials = _control_data(cache, all_runs)
    scorer = Scorer(trials)
    control = scorer.control()
    attach_trajectories(all_runs, cache)
    groups = group_by_case(all_runs)
    cases = [CONTROL, *[c for c in groups if c != CONTROL]]
    colours = figures.case_colours(cases)
    files: list[Path] = []

    scores = {CONTROL: control, **{c: [r.scores for r in rs] for c, rs in groups.items()}}
    files += figures.save(figures.scores_figure(scores, colours), out, "scores")

    robot = {c: _robot_counts(scorer, rs) for c, rs in groups.items()}
    fig = figures.distributions_figure(scorer.reference,
                                       {c: v for c, v in robot.items() if v is not None},
                                       scorer.bins.edges, colours)
    files += figures.save(fig, out, "distributions")

    arena = trials[0].arena
    n_min = int(round(MINUTE * trials[0].fps))
    paths: dict[str, tuple[np.ndarray, str] | None] = {
        CONTROL: (trials[0].positions[:n_min, 0], _label(None, trials[0], n_min, "fish 0"))}
    maps: dict[str, np.ndarray | None] = {
        CONTROL: figures.density(np.concatenate([t.positions.reshape(-1, 2) for t in trials]),
                                 arena)}
    for c, rs in groups.items():
        best = _best(rs)
        if best is None:
            paths[c] = maps[c] = None
            continue
        t = best.trajectories[0]
        paths[c] = (_robot_xy(t)[:n_min], _label(best, t, n_min, "robot"))
        xy = [_robot_xy(t) for r in rs for t in (r.trajectories or [])]
        maps[c] = figures.density(np.concatenate(xy), arena)
    files += figures.save(figures.traces_figure(paths, maps, arena, colours), out, "traces")

    logs = {c: [(r.path.name, r.log) for r in rs] for c, rs in groups.items()}
    files += figures.save(figures.evolution_figure(logs, colours), out, "evolution")
    return Report(groups, control, files)
