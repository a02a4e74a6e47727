"""Sim-to-sim transfer: controllers evolved in one simulation scored in the others.

A controller (a run directory) is rescored on its own training scenario(s) in each
``Condition``: the kinematic simulation or MuJoCo physics, nominal or domain-randomised
(``lure.physics.Randomisation``), with the recorded fish replayed or replaced by live
model fish reacting to the robot (``lure.sim.reactive.ReactiveFish``). Stochastic
conditions (randomised physics, reactive fish) repeat the genome ``draws`` times in the
population: each individual index gets its own physical draw and its own fish replica,
and the row reports the mean (and sd) over draws. ``gap`` is S minus the S of the
controller's own (training) condition, rescored the same way.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .controllers import Controller
from .evaluation import Evaluation, scenarios_and_scorer
from .features import FEATURES
from .trajectory import Trajectory

COLUMNS = ["controller", "trained_in", "condition", "own", "draws", *FEATURES, "S", "S_sd",
           "gap"]
# transfer.py --preset quick: physics runs smaller than the quick preset, to stay at minutes
QUICK_PHYSICS = {"population": 8, "generations": 6, "steps": 600}


@dataclass(frozen=True)
class Condition:
    """Where a controller is evaluated."""

    name: str
    physics: bool = False
    randomised: bool = False
    fish: str = "replay"  # or "model": reactive fish

    @property
    def stochastic(self) -> bool:
        return self.randomised or self.fish == "model"


CONDITIONS: dict[str, Condition] = {c.name: c for c in [
    Condition("kinematic/replay"),
    Condition("kinematic/reactive", fish="model"),
    Condition("physics/replay", physics=True),
    Condition("physics/reactive", physics=True, fish="model"),
    Condition("randomised/replay", physics=True, randomised=True),
    Condition("randomised/reactive", physics=True, randomised=True, fish="model"),
]}


def training_condition(config: Mapping[str, Any]) -> Condition:
    """The condition a run was evolved in (nominal physics or kinematics, its fish)."""
    sim = "physics" if config.get("physics") else "kinematic"
    fish = "reactive" if config.get("fish") == "model" else "replay"
    return CONDITIONS[f"{sim}/{fish}"]


def make_condition_simulation(condition: Condition, limits: Any, seed: int = 0) -> Any:
    """The simulation of ``condition``: kinematic or (randomised) physics, fish wrapped."""
    if condition.physics:
        from .physics import NOMINAL, PhysicsSimulation, Randomisation
        sim = PhysicsSimulation(limits=limits, seed=seed,
                                randomisation=Randomisation() if condition.randomised
                                else NOMINAL)
    else:
        from .sim import KinematicSimulation
        sim = KinematicSimulation(limits)
    if condition.fish == "model":
        from .sim.reactive import ReactiveFish
        sim = ReactiveFish(sim, seed=seed)
    return sim


def _load_run(run_dir: Path) -> tuple[Controller, dict[str, Any]]:
    run_dir = Path(run_dir)
    config = json.loads((run_dir / "config.json").read_text())
    return Controller.load(run_dir / "best_controller.npz"), config


def evaluate_condition(controller: Controller, config: Mapping[str, Any],
                       trials: Sequence[Trajectory], condition: Condition,
                       steps: int | None = None, draws: int = 4, seed: int = 0
                       ) -> dict[str, float]:
    """Mean features and S (and S's sd over draws) of ``controller`` in ``condition``, on
    the run's own trial(s) of ``trials``, first ``steps`` frames (default: the run's)."""
    chosen = config.get("trials") or [int(config.get("run", 0)) % len(trials)]
    n = steps or int(config["steps"])
    focal = int(config.get("focal", 0))
    scenarios, scorer = scenarios_and_scorer(trials, chosen, focal, n)
    scenarios[0].check(controller.spec)
    sim = make_condition_simulation(condition, controller.limits, seed)
    reps = max(1, draws) if condition.stochastic else 1
    try:
        ev = Evaluation(sim, controller.spec, scenarios, scorer, controller.normalisation)
        scores = ev(np.repeat(controller.genome[None], reps, axis=0))
    finally:
        close = getattr(getattr(sim, "backend", sim), "close", None)
        if close is not None:
            close()
    out = dict(zip(FEATURES, map(float, scores.features.mean(axis=0)), strict=True))
    return {**out, "S": float(scores.S.mean()), "S_sd": float(scores.S.std()), "draws": reps}


def transfer_table(controllers: Mapping[str, str | Path], trials: Sequence[Trajectory],
                   conditions: Sequence[Condition | str] | None = None,
                   steps: int | None = None, draws: int = 4, seed: int = 0,
                   progress: Any = None) -> list[dict[str, Any]]:
    """One row per (controller, condition); the controller's training condition is always
    evaluated (first) and ``gap`` is each row's S minus that condition's S.

    ``progress`` is called with ``(controller, condition)`` before each evaluation.
    """
    chosen = [CONDITIONS[c] if isinstance(c, str) else c
              for c in (conditions if conditions is not None else CONDITIONS.values())]
    rows: list[dict[str, Any]] = []
    for name, run_dir in controllers.items():
        controller, config = _load_run(Path(run_dir))
        own = training_condition(config)
        todo = [own, *[c for c in chosen if c.name != own.name]]
        block = []
        for cond in todo:
            if progress is not None:
                progress(name, cond.name)
            res = evaluate_condition(controller, config, trials, cond, steps, draws, seed)
            block.append({"controller": name, "trained_in": own.name, "condition": cond.name,
                          "own": cond.name == own.name, **res})
        for row in block:
            row["gap"] = row["S"] - block[0]["S"]
        order = {c.name: i for i, c in enumerate(chosen)}
        rows += sorted(block, key=lambda r: order.get(r["condition"], -1))
    return rows


def write_csv(rows: Sequence[Mapping[str, Any]], path: str | Path) -> Path:
    """The table as CSV (full precision)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    return path


def markdown_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The table as Markdown; the training condition in bold, gaps signed."""
    head = ["controller", "trained in", "evaluated in", "draws", *FEATURES, "S", "gap"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cond = f"**{r['condition']}**" if r["own"] else r["condition"]
        s = f"{r['S']:.3f}" + (f" ± {r['S_sd']:.3f}" if r["draws"] > 1 else "")
        gap = "—" if r["own"] else f"{r['gap']:+.3f}"
        cells = [r["controller"], r["trained_in"], cond, str(r["draws"]),
                 *(f"{r[k]:.3f}" for k in FEATURES), s, gap]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_markdown(rows: Sequence[Mapping[str, Any]], path: str | Path) -> Path:
    """The Markdown table into ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(markdown_table(rows))
    return path


def transfer_figure(rows: Sequence[Mapping[str, Any]], out: str | Path,
                    name: str = "transfer") -> list[Path]:
    """Grouped bars of S per condition for each controller (sd over draws as error bars),
    each bar annotated with its gap; writes ``out/name.png`` and ``.pdf``."""
    from .report import figures  # noqa: PLC0415 (matplotlib only when drawing)

    plt = figures.plt
    names = list(dict.fromkeys(r["controller"] for r in rows))
    conds = list(dict.fromkeys(r["condition"] for r in rows))
    width = 0.8 / len(conds)
    colours = plt.get_cmap("tab10")
    fig, ax = plt.subplots(figsize=(max(6.0, 0.7 * len(conds) * len(names) + 2), 4.2))
    for j, cond in enumerate(conds):
        for i, ctrl in enumerate(names):
            r = next((r for r in rows if r["controller"] == ctrl and r["condition"] == cond),
                     None)
            if r is None:
                continue
            x = i + (j - (len(conds) - 1) / 2) * width
            ax.bar(x, r["S"], width * 0.9, yerr=r["S_sd"] if r["draws"] > 1 else None,
                   color=colours(j % 10), edgecolor="k", hatch="//" if r["own"] else None,
                   capsize=2)
            text = "train" if r["own"] else f"{r['gap']:+.3f}"
            ax.text(x, r["S"] + r["S_sd"] + 0.01, text, ha="center", va="bottom",
                    fontsize=7, rotation=90)
    ax.set_xticks(range(len(names)), names)
    ax.set_ylabel("biomimetic score S")
    ax.set_ylim(0, 1.15)
    ax.set_title("Transfer: S per evaluation condition (hatched: training condition; "
                 "labels: gap in S)", fontsize=9)
    handles = [figures.Patch(facecolor=colours(j % 10), edgecolor="k", label=c)
               for j, c in enumerate(conds)]
    ax.legend(handles=handles, fontsize=7, ncol=min(3, len(conds)), loc="upper right")
    fig.tight_layout()
    return figures.save(fig, Path(out), name)


def ensure_run(config: Any, out: str | Path, trials: Sequence[Trajectory] | None = None,
               progress: bool = False, workers: int = 0) -> tuple[dict[str, Any], str]:
    """Evolve ``config`` into ``out`` unless done: a run with ``result.json`` is skipped,
    one with ``checkpoint.pkl`` resumed. Returns the result and what was done."""
    from .evolution import evolve  # noqa: PLC0415 (evolution imports the optimisers)

    out = Path(out)
    if (out / "result.json").is_file():
        return json.loads((out / "result.json").read_text()), "skipped"
    resume = (out / "checkpoint.pkl").is_file()
    result = evolve(config, out, resume=resume, progress=progress,
                    trials=list(trials) if trials is not None else None, workers=workers)
    return result, "resumed" if resume else "evolved"
