"""lure.io on the shared real data and on small files written by hand."""

from __future__ import annotations

import sys
import time
import types
from pathlib import Path

import numpy as np
import pytest

import lure.io.idtrackerai as npy_mod
from lure.arena import RingArena, SquareArena
from lure.errors import DataError
from lure.io import detect_format, load, load_trials, save
from lure.trajectory import ROBOT, Trajectory

GROUPS = ("fish_only", "Follower_model", "Despotic_model")
TIMINGS: dict[str, float] = {}


@pytest.fixture(scope="module")
def papaspyros(shared_data: Path) -> dict[str, list[Trajectory]]:
    out = {}
    for g in GROUPS:
        t0 = time.perf_counter()
        out[g] = load(shared_data / "papaspyros2019" / g)
        TIMINGS[g] = time.perf_counter() - t0
    return out


def test_fish_only(papaspyros: dict[str, list[Trajectory]]) -> None:
    trials = papaspyros["fish_only"]
    assert [t.name for t in trials] == [f"fish_only/{k}" for k in range(1, 8)]
    arena = trials[0].arena
    assert isinstance(arena, RingArena)
    assert 0.56 <= arena.centre[0] <= 0.58 and 0.56 <= arena.centre[1] <= 0.59
    assert 0.16 <= arena.r_inner <= 0.20 and 0.28 <= arena.r_outer <= 0.31
    for t in trials:
        assert t.arena is arena  # one arena fitted on all trials pooled
        assert t.n_agents == 6 and t.roles == ("fish",) * 6 and t.fps == 15
        assert 27_800 <= t.n_frames <= 28_100
        assert t.quality is not None and t.quality.shape == (t.n_frames, 6)
        xy = t.positions[np.isfinite(t.positions)]
        assert xy.min() >= 0 and xy.max() <= 1.11
        assert 0.05 <= np.nanmedian(t.speed) <= 0.2
        assert t.provenance["calibration"]["px_per_m"] == pytest.approx(1024 / 1.11)
        assert t.provenance["source"].endswith("trajectories_nogaps.txt")


@pytest.mark.parametrize("group", ["Follower_model", "Despotic_model"])
def test_robot_groups(papaspyros: dict[str, list[Trajectory]], shared_data: Path,
                      group: str) -> None:
    trials = papaspyros[group]
    assert [t.name for t in trials] == [f"{group}/{k}" for k in range(1, 11)]
    for k, t in enumerate(trials, start=1):
        idx = int((shared_data / "papaspyros2019" / group / f"{k}_{group}" /
                   "robot_index.txt").read_text())
        assert t.robot_indices == [idx] and t.roles.count(ROBOT) == 1
        assert t.n_agents == 6 and isinstance(t.arena, RingArena)


def test_loading_time(papaspyros: dict[str, list[Trajectory]]) -> None:
    assert sum(len(v) for v in papaspyros.values()) == 27
    total = sum(TIMINGS.values())
    print(f"27 papaspyros2019 trials loaded in {total:.2f} s ({TIMINGS})")
    assert total < 30  # ~3-4 s on an idle 2-core machine (arena fits included); loose bound


def test_headerless_file(shared_data: Path) -> None:
    """Follower_model/2 has no header line; it is still idTracker and keeps all its rows."""
    f = shared_data / "papaspyros2019/Follower_model/2_Follower_model/trajectories_nogaps.txt"
    assert detect_format(f) == "idtracker"
    t = load(f, arena=None)
    n_lines = sum(1 for line in f.read_text().splitlines() if line.strip())
    assert t.n_frames == n_lines and t.robot_indices == [5] and t.name == "Follower_model/2"


def test_mat_equals_txt(shared_data: Path) -> None:
    d = shared_data / "papaspyros2019/fish_only/1_fish_only"
    m = load(d / "trajectories_nogaps.mat", arena=None)
    t = load(d / "trajectories_nogaps.txt", arena=None)
    assert m.positions.shape == t.positions.shape
    np.testing.assert_array_equal(np.isnan(m.positions), np.isnan(t.positions))
    np.testing.assert_allclose(m.positions, t.positions, atol=1e-5)  # text: 0.01 px
    np.testing.assert_allclose(m.quality, t.quality, atol=1e-5)


def test_trial_folder_and_gaps(shared_data: Path) -> None:
    d = shared_data / "papaspyros2019/fish_only/1_fish_only"
    t = load(d, arena=None)  # a single trial folder -> one Trajectory, nogaps preferred
    assert isinstance(t, Trajectory) and t.provenance["source"].endswith("_nogaps.txt")
    raw0 = load(d / "trajectories.txt", arena=None, max_gap=0)
    raw7 = load(d / "trajectories.txt", arena=None)
    nan0, nan7 = np.isnan(raw0.positions).mean(), np.isnan(raw7.positions).mean()
    assert 0.1 < nan0 and 0 < nan7 < nan0  # short gaps filled, long ones stay NaN
    assert load_trials(d, arena=None)[0].name == "fish_only/1"


def test_collignon(shared_data: Path) -> None:
    trials = load(shared_data / "collignon2016/Homogeneous_10AB")
    assert len(trials) == 10 and trials[0].name.endswith("_01") and trials[9].name.endswith("_10")
    for t in trials:
        assert not t.identities and t.fps == 1 and t.n_agents == 10 and t.n_frames == 3601
        assert isinstance(t.arena, SquareArena) and 1.1 < t.arena.size < 1.3
        with pytest.raises(ValueError, match="identities"):
            _ = t.velocity


def _small_traj(**kw: object) -> Trajectory:
    rng = np.random.default_rng(0)
    pos = rng.uniform(0.1, 0.9, (50, 3, 2))
    pos[5:8, 1] = np.nan
    base = dict(positions=pos, fps=30.0, roles=("fish", "robot", "fish"),
                provenance={"name": "sim/1", "seed": np.int64(3), "note": "x"},
                arena=SquareArena(1.0), quality=rng.uniform(0, 1, (50, 3)))
    return Trajectory(**{**base, **kw})


@pytest.mark.parametrize("kw", [{}, {"arena": None, "quality": None, "identities": False},
                                {"arena": RingArena((0.5, 0.5), 0.1, 0.45)}])
def test_save_load_round_trip(tmp_path: Path, kw: dict) -> None:
    t = _small_traj(**kw)
    back = load(save(t, tmp_path / "t.csv"))
    assert back.fps == t.fps and back.roles == t.roles and back.arena == t.arena
    assert back.identities == t.identities
    assert back.provenance == {"name": "sim/1", "seed": 3, "note": "x"}
    np.testing.assert_allclose(back.positions, t.positions, atol=1e-6)  # NaN gaps kept
    if t.quality is None:
        assert back.quality is None
    else:
        np.testing.assert_allclose(back.quality, t.quality)


def test_round_trip_real_trial(shared_data: Path, tmp_path: Path) -> None:
    d = shared_data / "papaspyros2019/Follower_model/3_Follower_model"
    t = load(d).frames(0, 3000)
    back = load(save(t, tmp_path / "f3.csv"))
    assert back.provenance == t.provenance and back.roles == t.roles
    assert back.arena == t.arena and back.robot_indices == [3]
    np.testing.assert_allclose(back.positions, t.positions, atol=1e-6)


def test_hand_written_csv(tmp_path: Path) -> None:
    f = tmp_path / "hand.csv"
    f.write_text("time,id,x,y\n0.0,b,10,20\n0.0,a,30,40\n0.5,b,11,21\n0.5,a,31,41\n"
                 "1.0,a,32,\n1.0,b,12,22\n")
    t = load(f, units="cm", arena=None, max_gap=0)
    assert t.fps == 2 and t.n_frames == 3 and t.provenance["ids"] == ["b", "a"]
    np.testing.assert_allclose(t.positions[:, 0], [[0.1, 0.2], [0.11, 0.21], [0.12, 0.22]])
    assert np.isnan(t.positions[2, 1]).all()  # empty y -> unknown, never zero
    g = tmp_path / "frames.csv"
    g.write_text("frame,id,x,y\n1,0,0.1,0.2\n2,0,0.2,0.3\n")
    with pytest.raises(DataError, match="fps"):
        load(g, arena=None)
    assert load(g, fps=25, arena=None).n_frames == 2


def test_hand_written_cats(tmp_path: Path) -> None:
    f = tmp_path / "cats.txt"
    rows = ["time\tx1\ty1\tangle1\tx2\ty2\tangle2"]
    for k in (0, 1, 2, 4, 5):  # frame 3 dropped
        rows.append("\t".join(f"{v:g}" for v in (k * 0.1, k, 2 * k, 0.3, 50 - k, 7, 1.0)))
    f.write_text("\n".join(rows) + "\n")
    assert detect_format(f) == "cats"
    t = load(f, units="cm", arena=None, max_gap=0)
    assert t.fps == 10 and t.n_frames == 6 and t.provenance["missing_frames"] == 1
    np.testing.assert_allclose(t.positions[[0, 1, 2, 4, 5], 0, 0], [0, 0.01, 0.02, 0.04, 0.05])
    np.testing.assert_allclose(t.positions[5, 1], [0.45, 0.07])
    assert np.isnan(t.positions[3]).all()
    np.testing.assert_allclose(load(f, units="cm", arena=None).positions[3, 0], [0.03, 0.06])
    g = tmp_path / "unnamed.txt"
    g.write_text("time a b c d\n0 1 2 3 4\n1 1 2 3 4\n")
    with pytest.raises(DataError, match="columns_per_agent"):
        load(g, arena=None)
    assert load(g, arena=None, columns_per_agent=2).n_agents == 2


def _write_npy(path: Path, pickled: bool) -> np.ndarray:
    px = np.random.default_rng(1).uniform(0, 500, (40, 2, 2))
    if pickled:
        np.save(path, {"trajectories": px, "frames_per_second": 25, "body_length": 30.0,
                       "id_probabilities": np.full((40, 2, 1), 0.9)}, allow_pickle=True)
    else:
        np.save(path, px)
    return px


def test_idtrackerai(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    f = tmp_path / "session" / "trajectories.npy"
    f.parent.mkdir()
    px = _write_npy(f, pickled=True)
    with pytest.raises(DataError, match="allow_pickle"):
        load(f, px_per_m=1000, arena=None)
    with pytest.raises(DataError, match="units are unknown"):
        load(f, allow_pickle=True, arena=None)
    t = load(f, allow_pickle=True, px_per_m=1000, arena=None)
    assert t.fps == 25 and t.quality.shape == (40, 2) and t.provenance["body_length_px"] == 30
    np.testing.assert_allclose(t.positions, px / 1000)
    calls = []
    real_load = np.load
    monkeypatch.setattr(npy_mod.np, "load", lambda *a, **k: calls.append(k) or real_load(*a, **k))
    with pytest.raises(DataError, match="pickled"):
        load(f.parent, px_per_m=1000, allow_pickle=True, arena=None)  # folders never unpickle
    assert calls and not any(k.get("allow_pickle") for k in calls)
    plain = tmp_path / "plain.npy"
    px2 = _write_npy(plain, pickled=False)
    t2 = load(plain, fps=10, units="mm", arena=None)
    np.testing.assert_allclose(t2.positions, px2 / 1000)


def test_natural_order_flat_folder(tmp_path: Path) -> None:
    for k in (10, 2, 1):
        (tmp_path / f"trial{k}.csv").write_text(f"time,id,x,y\n0,0,0.{k},0.5\n1,0,0.5,0.5\n")
    (tmp_path / "README.md").write_text("not data")
    trials = load_trials(tmp_path, arena=None)
    assert [t.name.split("/")[-1] for t in trials] == ["trial1", "trial2", "trial10"]


def test_robot_index_out_of_range(tmp_path: Path) -> None:
    d = tmp_path / "3_grp"
    d.mkdir()
    (d / "trajectories_nogaps.txt").write_text(
        "X1\tY1\tProbId1\t\n" + "".join(f"{k}\t{k}\t1\n" for k in range(1, 6)))
    (d / "robot_index.txt").write_text("1\n")
    with pytest.raises(DataError, match="robot_index.txt.*out of range"):
        load(d, arena=None)
    (d / "robot_index.txt").write_text("0\n")
    t = load(tmp_path, arena=None)[0]
    assert t.name == "grp/3" and t.roles == (ROBOT,)


def test_errors_and_options(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    f = tmp_path / "x.csv"
    f.write_text("time,id,x,y\n0,0,0.1,0.2\n1,0,0.2,0.3\n")
    with pytest.raises(DataError, match="unknown format"):
        load(f, format="trex")
    with pytest.raises(DataError, match="no such file"):
        load(tmp_path / "missing.txt")
    with pytest.raises(TypeError, match="unknown option"):
        load(f, pixels_per_metre=3)
    with pytest.raises(DataError, match="x.csv.*fit an arena"):
        load(f)  # two points cannot define an arena
    arena = SquareArena(2.0)
    assert load(f, arena=arena).arena is arena and load(f, arena=None).arena is None
    assert isinstance(load_trials(f, arena=None), list)
    g = tmp_path / "weird.txt"
    g.write_text("hello world\n1 2\n")
    with pytest.raises(DataError, match="weird.txt: unknown format"):
        load(g)
    monkeypatch.setitem(sys.modules, "lure.datasets", None)
    monkeypatch.delattr("lure.datasets", raising=False)
    with pytest.raises(ImportError, match="lure.datasets"):
        load_trials("default")
    fake = types.ModuleType("lure.datasets")
    fake.default = lambda: f  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "lure.datasets", fake)
    monkeypatch.setattr("lure.datasets", fake, raising=False)
    assert len(load_trials("default", arena=None)) == 1
