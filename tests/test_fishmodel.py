"""The burst-and-coast fish model: arena, determinism, physiology, live mode, outputs."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from lure import RingArena, SquareArena
from lure.arena import arena_from_dict
from lure.atomic import write_json
from lure.fishmodel import FishParams, LiveFishGroup, calibrated, run_live, simulate
from lure.fishmodel.calibrate import from_unit, to_unit
from lure.fishmodel.params import BOUNDS, RING_PATH, load_params

RING = RingArena(centre=(0.567, 0.580), r_inner=0.171, r_outer=0.298)
SQUARE = SquareArena(1.0)
FPS = 15.0


@pytest.fixture(scope="module")
def params() -> FishParams:
    return calibrated()


@pytest.mark.parametrize("arena", [SQUARE, RING], ids=["square", "ring"])
def test_fish_stay_inside_arena(arena, params):
    trials = simulate(arena, 6, 4500, seed=3, params=params, replicas=3, noise=False)
    for t in trials:
        assert np.isfinite(t.positions).all()
        assert arena.contains(t.positions, params.margin - 1e-9).all()
    noisy = simulate(arena, 6, 4500, seed=3, params=params, replicas=1)[0]
    assert arena.contains(noisy.positions, -6 * params.noise - 1e-9).all()


def test_same_seed_same_output(params):
    a = simulate(RING, 5, 900, seed=11, params=params, replicas=2)
    b = simulate(RING, 5, 900, seed=11, params=params, replicas=2)
    c = simulate(RING, 5, 900, seed=12, params=params, replicas=2)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x.positions, y.positions)
    assert not np.allclose(a[0].positions, c[0].positions)
    assert not np.allclose(a[0].positions, a[1].positions)  # replicas are independent


def test_replica_k_does_not_depend_on_batch_size(params):
    one = simulate(SQUARE, 4, 600, seed=5, params=params, replicas=1)[0]
    three = simulate(SQUARE, 4, 600, seed=5, params=params, replicas=3)[0]
    np.testing.assert_array_equal(one.positions, three.positions)


def test_output_is_a_15fps_fish_trajectory(params):
    t = simulate(RING, 6, 300, seed=0, params=params)[0]
    assert t.positions.shape == (300, 6, 2) and t.fps == FPS and t.arena == RING
    assert t.roles == ("fish",) * 6 and t.provenance["model_version"]


@pytest.mark.parametrize("arena", [SQUARE, RING], ids=["square", "ring"])
def test_speed_and_turning_are_physiological(arena, params):
    trials = simulate(arena, 6, 9000, seed=1, params=params, replicas=2)
    speed = np.concatenate([t.speed.ravel() for t in trials])
    turn = np.abs(np.concatenate([t.angular_speed.ravel() for t in trials]))
    assert 0.03 <= np.nanmedian(speed) <= 0.2  # m/s; zebrafish 0.08-0.13 at 15 FPS
    assert np.nanquantile(speed, 0.99) < 0.6
    assert 0.2 <= np.nanmedian(turn) <= 4.0  # rad/s
    assert np.nanquantile(turn, 0.95) < 30.0
    steps = np.concatenate([np.hypot(*np.diff(t.positions, axis=0).T).ravel() for t in trials])
    assert np.mean(steps > 0.05) < 0.002  # jumps over 5 cm per frame are rare
    kicking = np.mean(speed > 0.01)
    assert kicking > 0.8  # fish keep swimming


def test_group_is_cohesive(params):
    from lure.features import pair_distances, polarisation
    t = simulate(SQUARE, 5, 9000, seed=2, params=params)[0]
    d = pair_distances(t.positions)
    assert np.median(d) < 0.35  # uniform random placement in a 1 m tank gives ~0.5
    assert np.nanmean(polarisation(t.heading)) > 0.45  # 5 random headings give ~0.40


def test_live_without_others_equals_batch(params):
    batch = simulate(RING, 4, 200, seed=9, params=params, burn_in=0.0)[0].positions
    group = LiveFishGroup(RING, 4, params)
    live = [group.reset(9)] + [group.step(None) for _ in range(199)]
    np.testing.assert_allclose(np.stack(live), batch, rtol=0, atol=1e-12)


def _circling_robot(n_frames: int, phase: float) -> np.ndarray:
    t = np.arange(n_frames) / FPS
    a = phase + 0.1 / 0.3 * t  # 0.1 m/s on a 0.3 m circle
    return np.stack([0.5 + 0.3 * np.cos(a), 0.5 + 0.3 * np.sin(a)], -1)[:, None, :]


def test_live_fish_react_to_moving_robot(params):
    n_frames, near, near_ghost = 2700, [], []
    for rep in range(4):
        robot = _circling_robot(n_frames, phase=rep)
        with_robot = run_live(SQUARE, 5, n_frames, robot, seed=rep, params=params, burn_in=5)
        ghost = run_live(SQUARE, 5, n_frames, None, seed=rep, params=params, burn_in=5)
        assert with_robot.roles == ("fish",) * 5 + ("robot",)
        np.testing.assert_array_equal(with_robot.positions[:, 5:], robot)
        for traj, acc in ((with_robot, near), (ghost, near_ghost)):
            d = np.hypot(*(traj.positions[:, :5] - robot).transpose(2, 0, 1))
            acc.append(np.mean(d < 0.1))
    assert np.mean(near) > 1.5 * np.mean(near_ghost)


def test_live_closed_loop_policy_sees_fish(params):
    seen = []

    def policy(frame, fish_xy):
        seen.append(fish_xy.copy())
        return fish_xy.mean(axis=0, keepdims=True)  # a robot that sits at the group centre

    traj = run_live(RING, 3, 50, policy, seed=0, params=params)
    assert len(seen) == 50
    np.testing.assert_allclose(traj.positions[:, 3], np.stack(seen).mean(axis=1))
    with pytest.raises(RuntimeError):
        LiveFishGroup(RING, 3, params).step(None)


def test_params_json_roundtrip(tmp_path, params):
    p = tmp_path / "p.json"
    write_json(p, {"params": params.to_dict(), "command": "x"})
    assert load_params(p) == params
    assert from_unit(to_unit(params), params).to_dict() == pytest.approx(params.to_dict())
    with pytest.raises(ValueError):
        FishParams.from_dict({"nope": 1.0})
    for k, (lo, hi) in BOUNDS.items():
        assert lo <= getattr(params, k) <= hi, k


def test_stored_ring_arena_matches_papaspyros():
    ring = arena_from_dict(json.loads(RING_PATH.read_text()))
    assert isinstance(ring, RingArena)
    assert abs(ring.centre[0] - 0.567) < 0.01 and abs(ring.centre[1] - 0.580) < 0.01
    assert 0.15 < ring.r_inner < 0.2 and 0.28 < ring.r_outer < 0.31


def test_default_dataset_cached_and_deterministic(tmp_path, monkeypatch):
    from lure import datasets
    monkeypatch.setenv("LURE_DATA", str(tmp_path))
    a = datasets.synthetic(n_trials=2, n_fish=3, minutes=0.5, seed=4)
    files = list((tmp_path / "fishmodel").glob("synthetic_*.npz"))
    assert len(files) == 1
    b = datasets.synthetic(n_trials=2, n_fish=3, minutes=0.5, seed=4)
    np.testing.assert_array_equal(a[1].positions, b[1].positions)
    datasets.synthetic(n_trials=2, n_fish=3, minutes=0.5, seed=5)
    assert len(list((tmp_path / "fishmodel").glob("synthetic_*.npz"))) == 2
    d = datasets.default()
    assert len(d) == 10 and all(t.positions.shape == (27000, 5, 2) for t in d)
    assert all(t.fps == FPS and t.arena == SquareArena(1.0) for t in d)


def test_generate_command_writes_loadable_trials(tmp_path):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    import fishmodel as cli

    from lure.io import load_trials
    assert cli.main(["generate", "--arena", "ring", "--fish", "3", "--trials", "2",
                     "--minutes", "0.2", "--seed", "1", "--out", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trial_01.csv", "trial_02.csv"]
    trials = load_trials(tmp_path)
    assert len(trials) == 2 and trials[0].positions.shape == (180, 3, 2)
    assert isinstance(trials[0].arena, RingArena) and trials[0].fps == FPS
    again = simulate(trials[0].arena, 3, 180, seed=1, params=calibrated(), replicas=2)
    np.testing.assert_allclose(trials[1].positions, again[1].positions, atol=1e-12)
