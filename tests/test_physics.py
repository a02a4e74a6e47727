"""MuJoCo physics: models compile, the lure follows, lags, stays in the tank, fails loudly."""

import mujoco
import numpy as np
import pytest

from lure import RingArena, SquareArena, Trajectory
from lure.controllers import ControllerSpec
from lure.physics import (
    LurePhysics,
    PhysicsError,
    PhysicsParams,
    PhysicsSimulation,
    Randomisation,
    compile_model,
    compose,
)
from lure.sim import make_scenario
from lure.sim.base import default_normalisation

RING = RingArena((0.57, 0.58), 0.18, 0.295)


def still_trial(arena, n_frames, start=(0.5, 0.5), n_fish=4, heading=0.0):
    """A trial whose focal fish starts at ``start`` facing ``heading``; others parked."""
    pos = np.full((n_frames, n_fish + 1, 2), np.nan)
    pos[:, 0] = start
    pos[1, 0] = np.add(start, 0.001 * np.array([np.cos(heading), np.sin(heading)]))
    pos[:, 1:] = arena.clamp(np.array([[0.2, 0.2], [0.8, 0.2], [0.2, 0.8], [0.8, 0.8]])[:n_fish],
                             0.02)
    return Trajectory(pos, 15.0, arena)


@pytest.fixture(scope="module")
def sim():
    s = PhysicsSimulation(threads=2)
    yield s
    s.close()


def drive(sim, arena, v, w=0.0, seconds=6.0, start=(0.5, 0.5), heading=0.0, n=1):
    frames = int(seconds * 15) + 1
    sc = make_scenario(still_trial(arena, frames, start, heading=heading), 0)
    sc = type(sc)(sc.trial, sc.focal, sc.others_xy, sc.others_heading,
                  np.array([*start, heading, 0.0, 0.0]))
    cmd = np.zeros((n, frames - 1, 2))
    cmd[..., 0], cmd[..., 1] = v, w
    return sim.drive(sc, cmd)


@pytest.mark.parametrize("arena,n_fish", [(SquareArena(), 4), (SquareArena(), 0), (RING, 5)])
def test_models_compile_with_mujoco_and_dm_control(arena, n_fish):
    from dm_control import mjcf

    m = compile_model(arena, n_fish)
    assert m.nmocap == n_fish and m.nu == 4
    phys = mjcf.Physics.from_mjcf_model(compose(arena, n_fish))
    assert phys.model.nq == m.nq
    assert LurePhysics(m).n_fish == n_fish


def test_constant_command_reaches_commanded_speed(sim):
    for v in (0.05, 0.15, 0.3):
        lure, _ = drive(sim, SquareArena(), v, seconds=2.5, start=(0.12, 0.5))
        speed = np.hypot(*np.diff(lure[0, :, :2], axis=0).T) * 15
        assert np.median(speed[10:]) == pytest.approx(v, rel=0.10), v


def test_constant_turn_rate(sim):
    lure, _ = drive(sim, SquareArena(), 0.1, w=1.0, seconds=4)
    yaw_rate = np.diff(lure[0, :, 2]) * 15
    assert np.median(yaw_rate[15:]) == pytest.approx(1.0, rel=0.10)


def test_zero_command_keeps_still(sim):
    lure, carrier = drive(sim, SquareArena(), 0.0, seconds=3)
    assert np.abs(lure[0, :, :2] - [0.5, 0.5]).max() < 1e-4
    assert np.abs(lure[0, :, 2]).max() < 1e-3


@pytest.mark.parametrize("arena,start,heading", [(SquareArena(), (0.9, 0.5), 0.0),
                                                 (SquareArena(), (0.5, 0.1), -np.pi / 2),
                                                 (RING, (0.57 + 0.24, 0.58), 0.0),
                                                 (RING, (0.57 + 0.22, 0.58), np.pi)])
def test_lure_never_passes_a_wall(sim, arena, start, heading):
    lure, carrier = drive(sim, arena, 0.4, seconds=3, start=start, heading=heading)
    # the lure's centre stays at least about its half-thickness inside every wall
    assert arena.wall_distance(lure[0, :, :2]).min() > 0.003
    offset = np.hypot(*(lure[0, -1, :2] - carrier[0, -1, :2]))
    if isinstance(arena, RingArena):
        # the carrier drives on under the corridor wall: the lure is left behind, decoupled
        assert offset > PhysicsParams().coupling_radius
    else:
        # the carrier's own fence stops it under the tank wall; the magnet presses on
        assert offset > 0.005


def test_excessive_acceleration_makes_the_lure_lag(sim):
    lure, carrier = drive(sim, SquareArena(), 0.43, seconds=1.5, start=(0.2, 0.5))
    lag = np.hypot(*(carrier[0, :, :2] - lure[0, :, :2]).T)
    assert lag.max() > 0.005  # it lags at the step...
    assert lag[-1] < lag.max() / 2  # ...and catches up when the speed is steady
    gentle, carrier2 = drive(sim, SquareArena(), 0.05, seconds=1.5, start=(0.2, 0.5))
    assert np.hypot(*(carrier2[0, :, :2] - gentle[0, :, :2]).T).max() < lag.max() / 3


def test_closed_loop_rollout_is_deterministic_and_inside():
    trial = still_trial(SquareArena(), 60)
    sc = make_scenario(trial, 0)
    spec = ControllerSpec("mlp", sc.n_inputs)
    genomes = np.random.default_rng(0).normal(0, 0.5, (4, spec.n_params))
    rnd = Randomisation()
    a = PhysicsSimulation(randomisation=rnd, seed=7, threads=2)
    b = PhysicsSimulation(randomisation=rnd, seed=7, threads=1)
    norm = default_normalisation(trial, a.limits)
    pa, pb = a.rollout(spec, genomes, sc, norm), b.rollout(spec, genomes, sc, norm)
    np.testing.assert_array_equal(pa, pb)
    c = PhysicsSimulation(randomisation=rnd, seed=8, threads=2)
    assert not np.array_equal(c.rollout(spec, genomes, sc, norm), pa)
    assert SquareArena().wall_distance(pa).min() > 0.003
    for s in (a, b, c):
        s.close()


def test_randomisation_draws_are_seeded():
    base = PhysicsParams()
    r = Randomisation()
    d1 = r.draw(base, np.random.default_rng(3))
    d2 = r.draw(base, np.random.default_rng(3))
    assert d1 == d2 and d1[0] != base
    assert 1 / 1.3 - 1e-9 <= d1[0].lure_mass / base.lure_mass <= 1.3 + 1e-9


def test_instability_is_reported_with_individual_and_frame():
    sim = PhysicsSimulation(params=PhysicsParams(coupling_stiffness=1e12, coupling_force=1e12,
                                                 coupling_damping=0.0), threads=1)
    trial = still_trial(SquareArena(), 30)
    sc = make_scenario(trial, 0)
    spec = ControllerSpec("mlp", sc.n_inputs)
    genomes = np.random.default_rng(1).normal(0, 1.0, (2, spec.n_params))
    with pytest.raises(PhysicsError, match=r"frame \d+.*individual"):
        sim.rollout(spec, genomes, sc, default_normalisation(trial, sim.limits))
    sim.close()


def test_no_drag_on_the_carrier():
    m = compile_model(SquareArena(), 0)
    phys = LurePhysics(m)
    d = mujoco.MjData(m)
    phys.place(d, np.array([0.5, 0.5]), 0.0)
    d.qvel[phys.dof["carrier_x"]] = 0.3
    d.qvel[phys.dof["lure_x"]] = 0.3
    mujoco.mj_forward(m, d)
    assert abs(d.qfrc_fluid[phys.dof["carrier_x"]]) < 1e-12
    assert d.qfrc_fluid[phys.dof["lure_x"]] < -1e-5  # water resists the lure


def test_randomised_draws_do_not_depend_on_the_batch():
    trial = still_trial(SquareArena(), 30)
    sc = make_scenario(trial, 0, index=3)
    spec = ControllerSpec("mlp", sc.n_inputs)
    genomes = np.random.default_rng(2).normal(0, 1.0, (4, spec.n_params))
    sim = PhysicsSimulation(randomisation=Randomisation(), seed=11, threads=1)
    norm = default_normalisation(trial, sim.limits)
    whole = sim.rollout(spec, genomes, sc, norm)
    part = sim.rollout(spec, genomes[2:], sc, norm, first=2)
    np.testing.assert_array_equal(whole[2:], part)
    sim.close()
