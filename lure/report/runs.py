"""Find, load and group run directories; rebuild the best robot's trajectories.

A run directory is any folder holding a ``result.json`` (see ``lure.evolution``).
``load_runs`` reads each one's config, result and log; ``group_by_case`` orders the
cases as the paper does (Control first, then the Sim-* cases, then anything else);
``attach_trajectories`` re-simulates each run's best controller on its trial(s).
"""

from __future__ import annotations

import csv
import json
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..controllers import Controller
from ..evolution import RunConfig, build_evaluation
from ..io import load_trials
from ..trajectory import Trajectory

CONTROL = "Control"
CASE_ORDER = [CONTROL, "Sim-MonoObj-MLP", "Sim-MultiObj-MLP", "Sim-MultiObj-ESN",
              "Sim-MonoObj-ESN", "Phys-MonoObj-MLP", "Phys-MultiObj-MLP", "Phys-MultiObj-ESN",
              "Phys-MonoObj-ESN"]
SCORE_KEYS = ("D", "L", "A", "P", "W", "S")

Data = str | Path | Sequence[Trajectory]


@dataclass
class Run:
    """One run directory: its config, final result, per-generation log and trajectories."""

    path: Path
    config: dict[str, Any]
    result: dict[str, Any]
    log: dict[str, np.ndarray] = field(default_factory=dict)
    trajectories: list[Trajectory] | None = None  # scenarios with the best robot in them
    resim_S: float | None = None  # S of the re-simulated best controller

    @property
    def case(self) -> str:
        return str(self.result.get("case") or self.config.get("case") or "unknown")

    @property
    def physics(self) -> bool:
        return bool(self.config.get("physics", False))

    @property
    def scores(self) -> dict[str, float]:
        """Final scores D, L, A, P, W, S of the best controller (NaN where missing)."""
        r = {**self.result, "S": self.result.get("S", self.result.get("best_S"))}
        return {k: float(r[k]) if r.get(k) is not None else float("nan") for k in SCORE_KEYS}


def find_runs(paths: Iterable[str | Path]) -> list[Path]:
    """Run directories (holding ``result.json``) given directly or found under ``paths``."""
    found: dict[Path, None] = {}
    for p in map(Path, paths):
        if not p.exists():
            raise FileNotFoundError(f"{p}: no such run directory")
        hits = [p / "result.json"] if (p / "result.json").is_file() else \
            sorted(p.rglob("result.json"))
        for h in hits:
            found[h.parent.resolve()] = None
    return list(found)


def _read_log(path: Path) -> dict[str, np.ndarray]:
    if not path.is_file():
        return {}
    with path.open() as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}

    def num(v: str | None) -> float:
        try:
            return float(v) if v not in (None, "") else np.nan
        except ValueError:
            return np.nan
    return {k: np.array([num(r.get(k)) for r in rows]) for k in rows[0]}


def load_run(path: str | Path) -> Run:
    """Read one run directory (``config.json`` is optional, ``result.json`` is not)."""
    path = Path(path)
    result = json.loads((path / "result.json").read_text())
    cfg_path = path / "config.json"
    config = json.loads(cfg_path.read_text()) if cfg_path.is_file() else {}
    return Run(path, config, result, _read_log(path / "log.csv"))


def load_runs(paths: Iterable[str | Path]) -> list[Run]:
    """``load_run`` of every run directory ``find_runs`` finds."""
    return [load_run(p) for p in find_runs(paths)]


def case_order(cases: Iterable[str]) -> list[str]:
    """Cases in the paper's order, unknown ones after, alphabetically."""
    cases = set(cases)
    known = [c for c in CASE_ORDER if c in cases]
    return known + sorted(cases - set(known))


def group_by_case(runs: Iterable[Run]) -> dict[str, list[Run]]:
    """Runs grouped by case, in ``case_order``; runs within a case by path."""
    groups: dict[str, list[Run]] = {}
    for r in runs:
        groups.setdefault(r.case, []).append(r)
    return {c: sorted(groups[c], key=lambda r: str(r.path)) for c in case_order(groups)}


def fish_only(trials: Sequence[Trajectory]) -> list[Trajectory]:
    """Each trial's fish, robots left out (as the evaluation's reference)."""
    return [t.fish_only() for t in trials]


class DataCache:
    """Loads each data set once; ``override`` replaces every run's configured data."""

    def __init__(self, override: Data | None = None):
        self.override = override
        self._cache: dict[str, list[Trajectory]] = {}

    def get(self, spec: Data | None) -> list[Trajectory]:
        spec = self.override if self.override is not None else spec
        if spec is None:
            spec = "default"
        if not isinstance(spec, str | Path):
            return list(spec)
        key = str(spec)
        if key not in self._cache:
            self._cache[key] = load_trials(spec)
        return self._cache[key]


def resimulate(run: Run, trials: Sequence[Trajectory]) -> tuple[list[Trajectory], float]:
    """The best controller re-run in its scenarios: trajectories and their mean S."""
    config = RunConfig.from_dict(run.config)
    evaluation, spec = build_evaluation(config, list(trials))
    ctrl = Controller.load(run.path / "best_controller.npz")
    if ctrl.spec != spec:
        warnings.warn(f"{run.path}: saved controller architecture {ctrl.spec} differs from "
                      f"the config's {spec}", stacklevel=2)
    genome = np.asarray(ctrl.genome, dtype=float)
    return evaluation.trajectories(genome), float(evaluation(genome[None]).S[0])


def attach_trajectories(runs: Iterable[Run], data: DataCache) -> None:
    """Fill ``run.trajectories`` and ``run.resim_S``; warn and skip what cannot be rebuilt."""
    for run in runs:
        if not run.config or not (run.path / "best_controller.npz").is_file():
            warnings.warn(f"{run.path}: no config.json or best_controller.npz; trajectory "
                          "not rebuilt", stacklevel=2)
            continue
        if run.physics:
            try:
                import lure.physics  # noqa: F401, PLC0415
            except ImportError as e:
                warnings.warn(f"{run.path}: physics run, but the physics simulation is not "
                              f"available ({e}); trajectory not rebuilt", stacklevel=2)
                continue
        try:
            trajs, s = resimulate(run, data.get(run.config.get("data")))
        except Exception as e:  # a report goes on without the runs it cannot rebuild
            warnings.warn(f"{run.path}: trajectory not rebuilt ({type(e).__name__}: {e})",
                          stacklevel=2)
            continue
        run.trajectories, run.resim_S = trajs, s
        best = run.scores["S"]
        if np.isfinite(best) and abs(s - best) > 1e-6:
            warnings.warn(f"{run.path}: re-simulated S = {s:.6f} differs from result.json's "
                          f"{best:.6f}: has its data changed since the run (e.g. 'default' "
                          "regenerated from new fish parameters)?", stacklevel=2)
