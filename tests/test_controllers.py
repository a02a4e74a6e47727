"""MLP and ESN kernels against a plain per-sample reference; genome mapping; save/load."""

import json

import numpy as np
import pytest

from lure import RingArena, SquareArena
from lure.controllers import Controller, ControllerSpec, step_batch
from lure.controllers.network import as_weights
from lure.geometry import arena_code
from lure.limits import MotionLimits
from lure.perception import Normalisation, heading_vectors, n_inputs, perceive_batch

from . import reference as ref

N_IN = n_inputs(4)
NORM = Normalisation(distance=1.414, wall=0.5, speed=0.43, angular_speed=21.0)


@pytest.mark.parametrize("kind", ["mlp", "esn"])
def test_genome_round_trip(kind):
    spec = ControllerSpec(kind, N_IN)
    g = np.random.default_rng(0).normal(size=spec.n_params)
    np.testing.assert_allclose(spec.pack(spec.unpack(g)), g, rtol=1e-12)
    # the effective weights are the genome scaled by 1/sqrt(fan-in)
    first = spec.layout()[0][0]
    assert np.std(spec.unpack(g)[first]) == pytest.approx(N_IN ** -0.5, rel=0.1)
    with pytest.raises(ValueError):
        spec.unpack(g[:-1])


def test_mlp_matches_reference():
    spec = ControllerSpec("mlp", N_IN)
    rng = np.random.default_rng(1)
    genomes = rng.normal(0, 0.5, (7, spec.n_params))
    x = rng.normal(0, 1, (7, N_IN))
    y = np.zeros((7, 2))
    r = np.zeros((7, spec.n_hidden), np.float32)
    step_batch(spec.code, spec.weights(genomes), N_IN, spec.n_hidden, x,
               as_weights(spec.reservoir_t), spec.leak, r, y)
    for i in range(7):
        np.testing.assert_allclose(y[i], ref.mlp(spec.unpack(genomes[i]), x[i]), atol=2e-5)


def test_esn_matches_reference_over_time():
    spec = ControllerSpec("esn", N_IN, reservoir_seed=3)
    assert np.max(np.abs(np.linalg.eigvals(spec.reservoir))) == pytest.approx(0.9)
    rng = np.random.default_rng(2)
    genomes = rng.normal(0, 0.3, (5, spec.n_params))
    r = np.zeros((5, spec.n_hidden), np.float32)
    y = np.zeros((5, 2))
    r_ref = [np.zeros(spec.n_hidden) for _ in range(5)]
    y_ref = [np.zeros(2) for _ in range(5)]
    for _ in range(20):
        x = rng.normal(0, 1, (5, N_IN))
        step_batch(spec.code, spec.weights(genomes), N_IN, spec.n_hidden, x,
                   as_weights(spec.reservoir_t), spec.leak, r, y)
        for i in range(5):
            r_ref[i], y_ref[i] = ref.esn(spec.unpack(genomes[i]), spec.reservoir, spec.leak,
                                         x[i], r_ref[i], y_ref[i])
            np.testing.assert_allclose(y[i], y_ref[i], atol=5e-5)
            np.testing.assert_allclose(r[i], r_ref[i], atol=5e-5)


@pytest.mark.parametrize("kind", ["mlp", "esn"])
@pytest.mark.parametrize(("n_in", "hidden"), [(5, 3), (8, 37), (13, 129)])
def test_odd_sizes_match_reference(kind, n_in, hidden):
    """Input counts and layer widths that leave tails in the grouped and tree sums."""
    spec = ControllerSpec(kind, n_in, n_hidden=hidden, reservoir_seed=1)
    rng = np.random.default_rng(hidden)
    genomes = rng.normal(0, 0.5, (3, spec.n_params))
    r = np.zeros((3, hidden), np.float32)
    y = np.zeros((3, 2))
    r_ref = [np.zeros(hidden) for _ in range(3)]
    y_ref = [np.zeros(2) for _ in range(3)]
    for _ in range(3):
        x = rng.normal(0, 1, (3, n_in))
        step_batch(spec.code, spec.weights(genomes), n_in, hidden, x,
                   as_weights(spec.reservoir_t), spec.leak, r, y)
        for i in range(3):
            p = spec.unpack(genomes[i])
            if kind == "mlp":
                y_ref[i] = ref.mlp(p, x[i])
            else:
                r_ref[i], y_ref[i] = ref.esn(p, spec.reservoir, spec.leak, x[i], r_ref[i],
                                             y_ref[i])
            np.testing.assert_allclose(y[i], y_ref[i], atol=5e-5)


def test_step_batch_refuses_a_wrong_architecture():
    spec = ControllerSpec("mlp", N_IN)
    genomes = spec.weights(np.zeros((2, spec.n_params)))
    with pytest.raises(ValueError, match="architecture"):
        step_batch(spec.code, genomes[:, :-1], N_IN, spec.n_hidden, np.zeros((2, N_IN)),
                   as_weights(spec.reservoir_t), spec.leak, np.zeros((2, 100), np.float32),
                   np.zeros((2, 2)))


@pytest.mark.parametrize("arena", [SquareArena(), RingArena((0.5, 0.5), 0.2, 0.3)])
def test_perception_matches_reference(arena):
    rng = np.random.default_rng(4)
    p_count = 9
    focal = arena.clamp(rng.uniform(0, 1, (p_count, 2)), 0.005)
    others = arena.clamp(rng.uniform(0, 1, (p_count, 4, 2)), 0.005)
    others[2, 1] = np.nan  # an agent lost by the tracker
    heading = rng.uniform(-np.pi, np.pi, (p_count, 4))
    heading[3, 0] = np.nan  # unknown heading
    state = np.column_stack([focal, rng.uniform(-np.pi, np.pi, p_count),
                             rng.uniform(0, 0.4, (p_count, 2)), rng.uniform(-5, 5, (p_count, 2))])
    out = np.empty((p_count, N_IN))
    kind, ap = arena_code(arena)
    perceive_batch(state, others, heading_vectors(heading), kind, ap, NORM.array(), out)
    for i in range(p_count):
        x = ref.perceive(state[i, :2], state[i, 2], *state[i, 3:], others[i], heading[i],
                         arena, NORM)
        np.testing.assert_allclose(out[i], x, atol=1e-12)
    assert np.all(np.abs(out) <= 1.0 + 1e-12)


@pytest.mark.parametrize("kind", ["mlp", "esn"])
def test_saved_controller_is_self_describing(tmp_path, kind):
    spec = ControllerSpec(kind, N_IN, reservoir_seed=5)
    g = np.random.default_rng(6).normal(size=spec.n_params)
    path = Controller(spec, g, NORM, MotionLimits(), info={"note": "test"}).save(tmp_path / "c.npz")
    back = Controller.load(path)
    assert back.spec == spec and back.normalisation == NORM
    np.testing.assert_array_equal(back.genome, g)
    # a robot-side program needs numpy only: named weights, equations, limits
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        w = {k: z[k] for k in z.files if k not in ("meta", "genome")}
    assert meta["architecture"]["kind"] == kind and "tanh" in meta["equations"]
    assert meta["limits"]["v_max"] == MotionLimits().v_max
    x = np.random.default_rng(7).normal(size=N_IN)
    if kind == "mlp":
        np.testing.assert_allclose(ref.mlp(w, x), ref.mlp(spec.unpack(g), x))
    else:
        np.testing.assert_allclose(w["Wres"], spec.reservoir)


def test_load_rejects_other_files(tmp_path):
    p = tmp_path / "x.npz"
    np.savez(p, a=np.zeros(3))
    with pytest.raises(ValueError, match="x.npz"):
        Controller.load(p)
    with pytest.raises(ValueError, match="unknown controller"):
        ControllerSpec("rnn", 3)
