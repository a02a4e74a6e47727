"""The report: run discovery and grouping, re-simulation, and every figure written."""

from __future__ import annotations

import importlib.util
import json
import shutil
import sys
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from lure import SquareArena
from lure.evolution import RunConfig, evolve
from lure.io import save
from lure.report import FIGURES, find_runs, group_by_case, load_runs, make_report
from lure.report.runs import DataCache, attach_trajectories

from .test_kinematic import random_trial

STEPS = 150
SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "report.py"


@pytest.fixture(scope="module")
def trials():
    return [random_trial(SquareArena(), 200, seed=s) for s in range(3)]


@pytest.fixture(scope="module")
def runs_dir(tmp_path_factory, trials):
    root = tmp_path_factory.mktemp("runs")
    base = dict(data="synthetic", population=4, generations=2, steps=STEPS, seed=1)
    specs = [("cmaes", "mlp", 0, "mono/run_00"), ("cmaes", "mlp", 1, "mono/run_01"),
             ("nsga3", "mlp", 0, "multi_mlp"), ("nsga3", "esn", 0, "nested/multi_esn")]
    for algo, ctrl, run, where in specs:
        evolve(RunConfig(algo=algo, controller=ctrl, run=run, **base), root / where,
               progress=False, trials=trials)
    phys = root / "phys"  # a physics run: its trajectory cannot be rebuilt here
    shutil.copytree(root / "multi_mlp", phys)
    for name in ("config.json", "result.json"):
        d = json.loads((phys / name).read_text())
        d["case"] = "Phys-MultiObj-MLP"
        if name == "config.json":
            d["physics"] = True
        (phys / name).write_text(json.dumps(d))
    return root


def test_find_and_group(runs_dir):
    assert len(find_runs([runs_dir])) == 5
    assert find_runs([runs_dir / "mono" / "run_00"]) == [(runs_dir / "mono/run_00").resolve()]
    assert len(find_runs([runs_dir / "mono", runs_dir])) == 5  # no duplicates
    groups = group_by_case(load_runs([runs_dir]))
    assert list(groups) == ["Sim-MonoObj-MLP", "Sim-MultiObj-MLP", "Sim-MultiObj-ESN",
                            "Phys-MultiObj-MLP"]
    assert len(groups["Sim-MonoObj-MLP"]) == 2
    run = groups["Sim-MonoObj-MLP"][0]
    assert set(run.scores) == {"D", "L", "A", "P", "W", "S"}
    assert list(run.log["generation"]) == [0, 1]
    with pytest.raises(FileNotFoundError):
        find_runs([runs_dir / "missing"])


def test_resimulation_matches_result(runs_dir, trials, monkeypatch):
    monkeypatch.setitem(sys.modules, "lure.physics", None)  # import fails
    runs = load_runs([runs_dir])
    with pytest.warns(UserWarning, match="physics"):
        attach_trajectories(runs, DataCache(trials))
    for run in runs:
        if run.physics:
            assert run.trajectories is None
            continue
        t = run.trajectories[0]
        assert t.n_frames == STEPS and len(t.robot_indices) == 1
        assert run.resim_S == pytest.approx(run.scores["S"], abs=1e-9)


def _not_blank(path):
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
    rgb = img[..., :3]
    assert rgb.std() > 0.05  # real content, not one flat colour
    assert (rgb.mean(axis=2) < 0.5).mean() > 0.005  # some dark ink: lines, text
    assert len(np.unique(rgb.reshape(-1, 3).round(2), axis=0)) > 20  # several colours


def test_report_writes_every_figure(runs_dir, trials, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "lure.physics", None)
    out = tmp_path / "figures"
    with pytest.warns(UserWarning, match="physics"):
        report = make_report([runs_dir], out, data=trials)
    expected = {out / f"{name}.{ext}" for name in FIGURES for ext in ("png", "pdf")}
    assert set(report.files) == expected
    for p in expected:
        assert p.stat().st_size > 1000, p
        if p.suffix == ".png":
            _not_blank(p)
        else:
            assert p.read_bytes()[:5] == b"%PDF-"
    assert len(report.control) == len(trials)
    assert "Phys-MultiObj-MLP" in report.runs


def test_script(runs_dir, trials, tmp_path, monkeypatch, capsys):
    spec = importlib.util.spec_from_file_location("report_script", SCRIPT)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    monkeypatch.setitem(sys.modules, "lure.physics", None)
    data = tmp_path / "data"
    for k, t in enumerate(trials):
        save(t, data / f"trial_{k}.csv")
    out = tmp_path / "fig"
    assert script.main([str(runs_dir / "mono"), "--out", str(out), "--data", str(data)]) == 0
    printed = capsys.readouterr().out.split()
    assert str(out / "scores.png") in printed and str(out / "evolution.pdf") in printed
    assert script.main([str(tmp_path / "nothing_here")]) == 2
