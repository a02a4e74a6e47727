"""Closed loop: fish from the calibrated model react to the robot, in both simulations."""

import numpy as np
import pytest

from lure import SquareArena
from lure.controllers import ControllerSpec
from lure.evaluation import Evaluation
from lure.score import Scorer
from lure.sim import KinematicSimulation, make_scenario
from lure.sim.base import default_normalisation
from lure.sim.reactive import ReactiveFish

from .test_kinematic import random_trial


def setup(backend, n_frames=150):
    trial = random_trial(SquareArena(), n_frames, seed=4)
    sc = make_scenario(trial, 0, index=0)
    spec = ControllerSpec("mlp", sc.n_inputs)
    genomes = np.random.default_rng(5).normal(0, 1.0, (3, spec.n_params))
    return ReactiveFish(backend, seed=1), sc, spec, genomes, default_normalisation(
        trial, backend.limits)


def test_reactive_fish_follow_their_own_robot():
    sim, sc, spec, genomes, norm = setup(KinematicSimulation())
    robot, fish = sim.rollout_group(spec, genomes, sc, norm)
    assert robot.shape == (3, sc.n_frames, 2) and fish.shape == (3, sc.n_frames, 4, 2)
    assert np.all(SquareArena().wall_distance(fish) > 0)
    # each individual's fish react to that individual's robot: the groups differ
    assert not np.allclose(fish[0, -1], fish[1, -1])
    again = sim.rollout_group(spec, genomes, sc, norm)
    np.testing.assert_array_equal(fish, again[1])
    # individual i's result does not depend on the batch it was evaluated in
    alone = sim.rollout_group(spec, genomes[2:], sc, norm, first=2)
    np.testing.assert_array_equal(alone[1][0], fish[2])
    # the robot perceives the live fish (its path differs from the replayed case)
    replay = KinematicSimulation().rollout(spec, genomes, sc, norm)
    assert not np.allclose(replay, robot)


def test_reactive_evaluation_scores_the_whole_group():
    sim, sc, spec, genomes, norm = setup(KinematicSimulation())
    ev = Evaluation(sim, spec, [sc], Scorer([sc.trial, random_trial(SquareArena(), 150, seed=6)]),
                    norm)
    scores = ev(genomes)
    assert scores.S.shape == (3,) and np.all((scores.S >= 0) & (scores.S <= 1))
    group = ev.trajectories(genomes[0])[0]
    assert group.robot_indices == [0] and group.n_agents == 5


def test_reactive_fish_in_physics():
    pytest.importorskip("mujoco")
    from lure.physics import PhysicsSimulation

    backend = PhysicsSimulation(threads=2)
    sim, sc, spec, genomes, norm = setup(backend, n_frames=45)
    robot, fish = sim.rollout_group(spec, genomes, sc, norm)
    assert np.isfinite(robot).all() and np.isfinite(fish).all()
    backend.close()
