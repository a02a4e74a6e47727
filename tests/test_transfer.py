"""Transfer table (kinematic <-> physics, replayed <-> reactive fish) and reproduce.py's
resumability, on tiny runs in small synthetic trials."""

from __future__ import annotations

import csv
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from lure import SquareArena
from lure.evolution import RunConfig, evolve
from lure.features import FEATURES
from lure.io import save
from lure.transfer import (
    CONDITIONS,
    transfer_figure,
    transfer_table,
    write_csv,
    write_markdown,
)

from .test_kinematic import random_trial

pytest.importorskip("mujoco")
STEPS = 60
SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def _script(name: str):
    spec = importlib.util.spec_from_file_location(f"{name}_script", SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def trials():
    return [random_trial(SquareArena(), 120, seed=s) for s in range(2)]


@pytest.fixture(scope="module")
def runs(tmp_path_factory, trials):
    root = tmp_path_factory.mktemp("transfer_runs")
    out = {}
    for physics in (False, True):
        cfg = RunConfig(data="synthetic", population=4, generations=1, steps=STEPS,
                        physics=physics, seed=3)
        evolve(cfg, root / cfg.case, progress=False, trials=trials)
        out[cfg.case] = root / cfg.case
    return out


def test_transfer_table(runs, trials, tmp_path):
    rows = transfer_table(runs, trials, None, STEPS, draws=2, seed=1)
    assert len(rows) == len(runs) * len(CONDITIONS)
    for name in runs:
        mine = [r for r in rows if r["controller"] == name]
        assert {r["condition"] for r in mine} == set(CONDITIONS)
        own = [r for r in mine if r["own"]]
        assert len(own) == 1 and own[0]["gap"] == 0.0
        assert own[0]["condition"] == ("physics/replay" if name.startswith("Phys")
                                       else "kinematic/replay")
        for r in mine:
            assert 0.0 <= r["S"] <= 1.0 and all(0.0 <= r[k] <= 1.0 for k in FEATURES)
            assert r["gap"] == pytest.approx(r["S"] - own[0]["S"])
            assert r["draws"] == (2 if CONDITIONS[r["condition"]].stochastic else 1)
    # the own condition rescored reproduces the run's evolution score (same steps, trial)
    kin = next(r for r in rows if r["controller"] == "Sim-MultiObj-MLP" and r["own"])
    import json
    best = json.loads((runs["Sim-MultiObj-MLP"] / "result.json").read_text())["best_S"]
    assert kin["S"] == pytest.approx(best)
    paths = [write_csv(rows, tmp_path / "t.csv"), write_markdown(rows, tmp_path / "t.md"),
             *transfer_figure(rows, tmp_path)]
    with paths[0].open() as f:
        assert len(list(csv.DictReader(f))) == len(rows)
    assert paths[1].read_text().count("\n") == len(rows) + 2
    assert paths[2].read_bytes()[:4] == b"\x89PNG" and paths[3].read_bytes()[:5] == b"%PDF-"


def test_transfer_script_with_runs(runs, trials, tmp_path, capsys):
    data = tmp_path / "data"
    for k, t in enumerate(trials):
        save(t, data / f"trial_{k}.csv")
    out = tmp_path / "out"
    argv = ["--runs", *map(str, runs.values()), "--data", str(data), "--out", str(out),
            "--draws", "1", "--steps", str(STEPS), "--conditions", "kinematic/replay",
            "physics/replay"]
    assert _script("transfer").main(argv) == 0
    printed = capsys.readouterr().out
    assert str(out / "transfer.md") in printed and (out / "transfer.pdf").is_file()


def test_reproduce_resumes(trials, tmp_path, capsys, monkeypatch):
    data = tmp_path / "data"
    for k, t in enumerate(trials):
        save(t, data / f"trial_{k}.csv")
    out = tmp_path / "protocol"
    argv = ["--preset", "quick", "--out", str(out), "--runs", "1", "--data", str(data),
            "--generations", "1", "--population", "4", "--steps", str(STEPS)]
    script = _script("reproduce")
    assert script.main(argv) == 0
    results = sorted(out.rglob("result.json"))
    assert len(results) == 6  # 3 cases x 1 run x 2 simulations
    assert {p.parent.relative_to(out).parts[0] for p in results} == {"kinematic", "physics"}
    assert (out / "figures" / "scores.png").is_file()
    assert "Control" in capsys.readouterr().out
    mtimes = {p: p.stat().st_mtime_ns for p in results}
    # a killed run (checkpoint, no result) is resumed; finished runs are not touched
    killed = out / "kinematic" / "Sim-MultiObj-ESN" / "run_0"
    expected = (killed / "result.json").read_text()
    (killed / "result.json").unlink()

    import lure.evolution
    calls = []
    real = lure.evolution.evolve

    def spy(config, where, resume=False, **kw):
        calls.append((Path(where), resume))
        return real(config, where, resume=resume, **kw)

    monkeypatch.setattr(lure.evolution, "evolve", spy)
    assert script.main([*argv, "--no-report"]) == 0
    assert calls == [(killed, True)]
    assert "1 resumed, 5 skipped" in capsys.readouterr().out
    new = (killed / "result.json").read_text()
    import json
    a, b = json.loads(expected), json.loads(new)
    assert a["best_S"] == b["best_S"]
    assert all(p.stat().st_mtime_ns == m for p, m in mtimes.items() if p.parent != killed)
    assert np.isfinite(b["best_S"])
