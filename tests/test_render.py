"""Headless rendering and camera tracking: videos are right, agents are where they should
be, tracking recovers their positions, and a missing GL stack fails clearly."""

import inspect
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

# ruff: noqa: E402
import cv2
import numpy as np
import pytest

from lure import SquareArena, Trajectory
from lure import render as lr
from lure.physics import PhysicsParams
from lure.physics.meshes import fish_mesh, silhouette_centroid
from lure.physics.model import FISH_LENGTH
from lure.physics.physics import fish_mocap
from lure.track import (
    FISH_HEIGHT,
    LURE_HEIGHT,
    LURE_LENGTH,
    STAMP_BOX,
    Camera,
    track,
    tracking_errors,
)
from lure.track import FISH_LENGTH as TRACK_FISH_LENGTH

FPS = 15.0
ARENA = SquareArena(1.0)


def circles(n_frames: int) -> np.ndarray:
    """Three fish on circles in separate quadrants and a robot on one in the middle."""
    t = np.arange(n_frames) / FPS
    centres = np.array([[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.6, 0.65]])
    radius = np.array([0.08, 0.1, 0.06, 0.12])
    omega = np.array([1.5, -1.2, 2.0, 1.0])  # rad/s: 0.12-0.15 m/s
    a = omega * t[:, None]
    return centres + radius[:, None] * np.stack([np.cos(a), np.sin(a)], axis=-1)


@pytest.fixture(scope="module")
def gl() -> str:
    """The GL backend; skips (saying what to install) on a machine without one."""
    error = lr.probe_backend(lr.current_backend())
    if error is not None:
        pytest.skip(str(lr.backend_error({lr.current_backend(): error})))
    return lr.current_backend()


@pytest.fixture(scope="module")
def clip(gl) -> lr.Clip:
    traj = Trajectory(circles(45), FPS, ARENA, roles=("fish", "fish", "fish", "robot"))
    return lr.clip_from_trajectory(traj)


@pytest.fixture(scope="module")
def video(clip, tmp_path_factory):
    return lr.render_video(clip, tmp_path_factory.mktemp("render") / "clip.mp4", progress=False)


def read_video(path):
    cap = cv2.VideoCapture(str(path))
    meta = (int(cap.get(cv2.CAP_PROP_FRAME_COUNT)), cap.get(cv2.CAP_PROP_FPS),
            int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT)))
    frames = []
    while True:
        ok, f = cap.read()
        if not ok:
            break
        frames.append(cv2.cvtColor(f, cv2.COLOR_BGR2RGB))
    cap.release()
    return meta, np.array(frames)


def test_constants_match_the_physics_model():
    assert inspect.signature(fish_mocap).parameters["z"].default == FISH_HEIGHT
    assert PhysicsParams().lure_height == LURE_HEIGHT
    assert PhysicsParams().lure_length == LURE_LENGTH
    assert FISH_LENGTH == TRACK_FISH_LENGTH


@pytest.mark.parametrize("length", [0.035, 0.075])
def test_mesh_origin_is_the_top_view_centroid(length):
    cx, cy = silhouette_centroid(fish_mesh(length), rows=800, cols=4000)
    assert abs(cx) < 1e-3 * length and abs(cy) < 1e-3 * length


def test_camera_model():
    cam = Camera()
    np.testing.assert_allclose(cam.to_pixels(np.array([[0.0, 1.0], [1.0, 0.0]])),
                               [[-0.5, -0.5], [499.5, 499.5]])
    # a point 2 cm up, off centre, is seen further out by 1 / (1 - 0.02)
    uv = cam.to_pixels(np.array([0.9, 0.5]), 0.02)
    assert uv[0] + 0.5 == pytest.approx(250 + 0.4 * 500 / 0.98)
    xy = np.random.default_rng(0).random((10, 2))
    np.testing.assert_allclose(cam.to_world(cam.to_pixels(xy, 0.012), 0.012), xy)


def test_video_file_is_a_15_fps_500_px_clip(video, clip):
    (count, fps, width, height), frames = read_video(video.path)
    assert (count, len(frames), fps, width, height) == (45, 45, 15.0, 500, 500)
    assert not list(video.path.parent.glob(".*.mp4"))  # the temporary file is gone
    assert video.fps > 0


def test_agents_are_where_they_should_be(video, clip):
    _, frames = read_video(video.path)
    xy, z = clip.agents_xyz()
    uv = Camera().to_pixels(xy, z)
    rows, cols = np.indices((500, 500))
    for t in (0, 22, 44):
        f = frames[t].astype(int)
        grey, red_blue = f.mean(axis=-1), f[..., 0] - f[..., 2]
        for k in range(4):
            near = np.hypot(cols - uv[t, k, 0], rows - uv[t, k, 1]) <= 4
            if k < 3:
                assert grey[near].min() < 80, f"no dark fish {k} at frame {t}"
                assert red_blue[near].max() < 60
            else:
                assert red_blue[near].max() > 120, f"no orange lure at frame {t}"
        far = np.min([np.hypot(cols - u, rows - v) for u, v in uv[t]], axis=0) > 40
        x0, y0, x1, y1 = STAMP_BOX
        far[y0:y1 + 1, x0:x1 + 1] = False
        assert grey[far].min() > 235, "the tank is not white away from the agents"


def test_tracking_a_rendered_clip_recovers_the_positions(video, clip):
    xy, _ = clip.agents_xyz()
    tracked = track(video.path, ["fish", "fish", "fish", "robot"], arena=ARENA)
    assert tracked.fps == FPS and tracked.n_frames == 45 and tracked.roles[3] == "robot"
    e = tracking_errors(tracked.positions, xy)
    assert e["identity_rms"] < 1.5e-3 and e["switches"] == 0 and e["coverage"] > 0.97
    median = track(video.path, ["fish", "fish", "fish", "robot"], background="median")
    assert tracking_errors(median.positions, xy)["identity_rms"] < 1.5e-3
    frames = lr.render_frames(clip)  # uncompressed frames: better still
    e2 = tracking_errors(track(frames, ["fish"] * 3 + ["robot"], fps=FPS).positions, xy)
    assert e2["identity_rms"] < 1.0e-3 and e2["coverage"] > 0.97


def test_merged_fish_are_nan_never_zero(gl):
    n = 60
    x = np.linspace(0.3, 0.7, n)
    pos = np.stack([np.column_stack([x, np.full(n, 0.5)]),  # head-on crossing at frame 30
                    np.column_stack([x[::-1], np.full(n, 0.502)])], axis=1)
    clip = lr.clip_from_trajectory(Trajectory(pos, FPS, ARENA))
    tracked = track(lr.render_frames(clip), ["fish", "fish"], fps=FPS, initial=pos[0])
    p = tracked.positions
    lost = ~np.isfinite(p).all(axis=-1)
    assert lost[25:36].any() and not lost[:20].any() and not lost[-15:].any()
    assert not (p == 0).any()
    e = tracking_errors(p, pos)
    assert e["rms"] < 1.5e-3


def test_no_gl_backend_fails_naming_the_libraries(monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("gladLoadGL error")

    monkeypatch.setattr(lr.mujoco, "Renderer", broken)
    monkeypatch.setattr(lr, "probe_backend", lambda name, timeout=0: f"cannot load lib{name}")
    model = lr.compile_model(ARENA, 1)
    with pytest.raises(lr.GLBackendError) as err:
        lr.open_renderer(model)
    text = str(err.value)
    for word in ("libEGL", "libegl1", "libOSMesa", "libosmesa6", "gladLoadGL"):
        assert word in text
    assert err.value.fallback is None
    with pytest.raises(lr.GLBackendError, match="libosmesa6"):
        lr.check_backends()
    # OSMesa works: the error says so and names it as the fallback
    monkeypatch.setattr(lr, "probe_backend", lambda name, timeout=0:
                        None if name == "osmesa" else "cannot load libEGL")
    with pytest.raises(lr.GLBackendError) as err:
        lr.open_renderer(model)
    assert err.value.fallback == "osmesa" and "MUJOCO_GL=osmesa" in str(err.value)


def test_render_script_replays_data(gl, tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "scripts"))
    import render as script  # scripts/render.py

    out = tmp_path / "replay.mp4"
    assert script.main(["--replay", "default", "--trial", "1", "--seconds", "2", "--trails",
                        "--out", str(out), "--quiet"]) == 0
    (count, fps, width, _), _ = read_video(out)
    assert (count, fps, width) == (30, 15.0, 500)
    assert script.main(["--replay", "default", "--trial", "99", "--quiet"]) == 2


def test_one_minute_of_a_real_scenario_is_tracked_to_millimetres(gl, tmp_path):
    """Default data trial 0: 4 fish replayed and a robot driven by an MLP (kinematic), one
    minute rendered, encoded, tracked back and compared with the simulation."""
    from lure.controllers import Controller, ControllerSpec
    from lure.datasets import default
    from lure.limits import MotionLimits
    from lure.sim.base import default_normalisation

    trial = default()[0]
    spec = ControllerSpec("mlp", 27)
    genome = np.random.default_rng(5).normal(0, 0.3, spec.n_params)  # it swims 1 m
    limits = MotionLimits()
    ctrl = Controller(spec, genome, default_normalisation(trial, limits), limits)
    clip = lr.controller_clip(ctrl, trial, focal=0, n_frames=900)
    done = lr.render_video(clip, tmp_path / "minute.mp4", progress=False)
    t0 = time.perf_counter()
    tracked = track(done.path, ["fish"] * 4 + ["robot"], arena=trial.arena)
    seconds = time.perf_counter() - t0
    xy, _ = clip.agents_xyz()
    fish = tracking_errors(tracked.positions[:, :4], xy[:, :4])
    lure = tracking_errors(tracked.positions[:, 4:], xy[:, 4:])
    print(f"\nrender {done.fps:.0f} FPS; tracking {900 / seconds:.0f} FPS; fish {fish}; "
          f"lure {lure}")
    assert np.hypot(*np.diff(xy[:, 4], axis=0).T).sum() > 0.5  # the robot does move
    assert fish["rms"] <= 5e-3 and fish["coverage"] > 0.7
    assert lure["identity_rms"] <= 5e-3 and lure["coverage"] > 0.9 and lure["switches"] == 0


def test_render_benchmark(gl):
    assert lr.render_benchmark(seconds=1.0) > 0
