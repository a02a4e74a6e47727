"""The fused kinematic rollout against the reference loop; arena and speed bounds;
the fast focal scorer against the general one."""

import numpy as np
import pytest

from lure import RingArena, SquareArena, Trajectory
from lure.controllers import ControllerSpec
from lure.focal import FocalScorer
from lure.limits import MotionLimits
from lure.score import Scorer
from lure.sim import KinematicSimulation, make_scenario
from lure.sim.base import default_normalisation
from lure.trajectory import wrap_angle

from . import reference as ref


def random_trial(arena, n_frames=400, n_fish=5, seed=0):
    rng = np.random.default_rng(seed)
    pos = np.empty((n_frames, n_fish, 2))
    pos[0] = arena.clamp(rng.uniform(0, 1, (n_fish, 2)), 0.02)
    for t in range(1, n_frames):
        pos[t] = arena.clamp(pos[t - 1] + rng.normal(0, 0.006, (n_fish, 2)), 0.01)
    return Trajectory(pos, 15.0, arena)


def reference_rollout(spec, genome, sc, norm, limits, margin, n_steps):
    w = spec.unpack(genome)
    x, y, th, v, om = sc.init
    vp, wp = v, om
    r, yprev = np.zeros(spec.n_hidden), np.zeros(2)
    arena, dt = sc.trial.arena, sc.trial.dt
    out = [(x, y)]
    for t in range(n_steps):
        inp = ref.perceive(np.array([x, y]), th, v, vp, om, wp, sc.others_xy[t],
                           np.arctan2(sc.others_heading[t, :, 1], sc.others_heading[t, :, 0]),
                           arena, norm)
        if spec.kind == "mlp":
            o = ref.mlp(w, inp)
        else:
            r, o = ref.esn(w, spec.reservoir, spec.leak, inp, r, yprev)
            yprev = o
        vn = np.clip(v + limits.dv_max * o[0], 0, limits.v_max)
        wn = np.clip(om + limits.dw_max * o[1], -limits.w_max, limits.w_max)
        th = float(wrap_angle(th + wn * dt))
        new = np.array([x + vn * dt * np.cos(th), y + vn * dt * np.sin(th)])
        c = arena.clamp(new, margin)
        if not np.allclose(c, new, atol=0, rtol=0):
            moved = np.hypot(*(c - [x, y]))
            if moved > vn * dt:
                c = arena.clamp(np.array([x, y]) + (c - [x, y]) * (vn * dt / moved), margin)
            vn = np.hypot(*(c - [x, y])) / dt
        vp, wp, v, om, (x, y) = v, om, vn, wn, c
        out.append((x, y))
    return np.array(out)


@pytest.mark.parametrize("kind", ["mlp", "esn"])
@pytest.mark.parametrize("arena", [SquareArena(), RingArena((0.5, 0.5), 0.2, 0.3)])
def test_rollout_matches_reference(kind, arena):
    sc = make_scenario(random_trial(arena), 0, 40)
    spec = ControllerSpec(kind, sc.n_inputs)
    sim = KinematicSimulation()
    norm = default_normalisation(sc.trial, sim.limits)
    genomes = np.random.default_rng(1).normal(0, 0.3, (3, spec.n_params))
    paths = sim.rollout(spec, genomes, sc, norm)
    for i in range(3):
        expect = reference_rollout(spec, genomes[i], sc, norm, sim.limits, sim.margin, 39)
        np.testing.assert_allclose(paths[i], expect, atol=1e-4)


@pytest.mark.parametrize("arena", [SquareArena(), RingArena((0.5, 0.5), 0.2, 0.3)])
def test_robot_stays_inside_and_within_limits(arena):
    sc = make_scenario(random_trial(arena, 1500), 0)
    spec = ControllerSpec("mlp", sc.n_inputs)
    sim = KinematicSimulation()
    genomes = np.random.default_rng(2).normal(0, 2.0, (12, spec.n_params))
    paths = sim.rollout(spec, genomes, sc, default_normalisation(sc.trial, sim.limits))
    assert np.all(arena.wall_distance(paths) >= sim.margin - 1e-9)
    step = np.hypot(*np.diff(paths, axis=1).transpose(2, 0, 1))
    # re-clamping a shortened move onto the curved wall may add a fraction of a mm
    assert step.max() <= MotionLimits().v_max * sc.trial.dt * 1.05


def test_rollout_is_deterministic():
    sc = make_scenario(random_trial(SquareArena(), 600), 1)
    spec = ControllerSpec("esn", sc.n_inputs)
    sim = KinematicSimulation()
    g = np.random.default_rng(3).normal(0, 0.5, (6, spec.n_params))
    norm = default_normalisation(sc.trial, sim.limits)
    np.testing.assert_array_equal(sim.rollout(spec, g, sc, norm), sim.rollout(spec, g, sc, norm))
    # an individual's path does not depend on the rest of the population
    np.testing.assert_array_equal(sim.rollout(spec, g, sc, norm)[4],
                                  sim.rollout(spec, g[4:5], sc, norm)[0])


def test_wrong_input_size_refused():
    sc = make_scenario(random_trial(SquareArena(), 50), 0)
    spec = ControllerSpec("mlp", sc.n_inputs + 5)
    sim = KinematicSimulation()
    with pytest.raises(ValueError, match="inputs"):
        sim.rollout(spec, np.zeros((1, spec.n_params)), sc,
                    default_normalisation(sc.trial, sim.limits))


def test_focal_scorer_equals_general_scorer():
    arena = SquareArena()
    trials = [random_trial(arena, 900, seed=s) for s in range(3)]
    scorer = Scorer(trials)
    robot = random_trial(arena, 900, n_fish=1, seed=9).positions[:, 0]
    robot[100:110] = np.nan
    fast = FocalScorer(scorer, trials[1], focal=2)
    slow = scorer.score(fast.robot_trajectory(robot))
    for k, v in fast.score(robot).items():
        assert v == pytest.approx(slow[k], abs=1e-9), k
    # batched: each row equals the single-path score
    batch = fast.score_batch(np.stack([robot, trials[0].positions[:, 0]]))
    assert batch[0, -1] == pytest.approx(slow["S"], abs=1e-9)
    other = scorer.score(fast.robot_trajectory(trials[0].positions[:, 0]))
    assert batch[1, -1] == pytest.approx(other["S"], abs=1e-9)


def test_a_robot_that_never_moves_scores_zero_on_angular_speed():
    trials = [random_trial(SquareArena(), 300, seed=s) for s in range(2)]
    fs = FocalScorer(Scorer(trials), trials[0], focal=0, exclude=0)
    still = np.full((300, 2), 0.5)
    row = fs.score(still)
    assert row["A"] == 0.0 and row["S"] == 0.0 and row["D"] > 0
