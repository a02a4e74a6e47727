"""Headless overhead videos of the tank, like the rig's camera, with MuJoCo's renderer.

A ``Clip`` holds per frame the fish's poses (mocap) and the lure's (and carrier's) x, y,
yaw. ``OverheadRenderer`` poses the scene (lure and carrier joints' qpos, fish mocap,
``mj_kinematics``) and renders the "overhead" camera with geom groups 2 and 3 hidden
(water, table, fence, carrier, collision geoms): white tank, dark fish, orange lure.
``render_video`` is a two-stage pipeline: the main thread renders into a ring of
preallocated frames, a writer thread draws trails and time stamp and encodes (OpenCV,
mp4v); the file is written atomically.

``MUJOCO_GL=egl`` unless set, ``osmesa`` as the fallback. MuJoCo binds its GL backend at
import, so a process cannot switch: when the current one fails, ``open_renderer`` probes
the others in subprocesses and raises ``GLBackendError`` naming one that works
(``.fallback``; scripts/render.py re-runs itself with it) or, when none does, the
missing libraries and their Debian packages.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

# ruff: noqa: E402
import ctypes.util
import queue
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import cv2
import mujoco
import numpy as np
from tqdm.auto import tqdm

from .arena import Arena
from .physics import PhysicsParams, compile_model
from .physics.physics import LurePhysics, fish_mocap
from .track import FISH_HEIGHT, STAMP_BOX, Camera
from .trajectory import Trajectory

# backend -> (library, ctypes name, Debian package)
BACKENDS = {"egl": ("libEGL", "EGL", "libegl1"), "osmesa": ("libOSMesa", "OSMesa", "libosmesa6")}
SIZE = 500  # px, the offscreen buffer of models/tank.xml and the rig's camera
PARKED = (-1.0, -1.0)  # a lure position outside the camera's view
FISH_TRAIL = (230, 160, 90)  # BGR: blue trails, STAMP text; no tracker class (track.py)
LURE_TRAIL = (110, 170, 40)  # BGR: green
STAMP = (140, 60, 20)  # BGR: dark blue
_PROBE = "import mujoco; c = mujoco.GLContext(16, 16); c.make_current(); c.free()"


class GLBackendError(RuntimeError):
    """No usable OpenGL backend in this process; ``fallback`` names one that works."""

    def __init__(self, message: str, fallback: str | None = None):
        super().__init__(message)
        self.fallback = fallback


def current_backend() -> str:
    """The GL backend MuJoCo bound when it was imported (MUJOCO_GL at that time)."""
    name = getattr(getattr(mujoco, "GLContext", None), "__module__", "").rsplit(".", 1)[-1]
    return name if name in ("egl", "osmesa", "glfw") else os.environ.get("MUJOCO_GL", "egl")


def probe_backend(name: str, timeout: float = 120.0) -> str | None:
    """None if MuJoCo opens an offscreen GL context with ``MUJOCO_GL=name`` (tried in a
    subprocess), else the error."""
    env = {**os.environ, "MUJOCO_GL": name}
    env.pop("PYOPENGL_PLATFORM", None)
    try:
        r = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True,
                           text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return f"timed out after {timeout:g} s"
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    return None if r.returncode == 0 else (lines[-1] if lines else f"exit {r.returncode}")


def backend_error(tried: dict[str, str | None]) -> GLBackendError:
    """The error for backends ``tried`` (name -> error or None): a fallback or what to install."""
    works = [n for n, e in tried.items() if e is None]
    report = "\n".join(f"  MUJOCO_GL={n}: {e or 'works'}" for n, e in tried.items())
    if works:
        return GLBackendError(f"offscreen rendering failed with MUJOCO_GL={current_backend()} "
                              f"but works with MUJOCO_GL={works[0]}; run with it:\n{report}",
                              fallback=works[0])
    hints = [f"  {lib}: {'found' if ctypes.util.find_library(c) else 'not found'}; "
             f"on Debian/Ubuntu: apt-get install {pkg}" for lib, c, pkg in BACKENDS.values()]
    return GLBackendError("no OpenGL backend for headless rendering works (tried EGL and "
                          f"OSMesa):\n{report}\nInstall one of:\n" + "\n".join(hints))


def check_backends() -> str:
    """The first backend that works (probed in subprocesses); GLBackendError if none."""
    tried = {name: probe_backend(name) for name in BACKENDS}
    works = [name for name, e in tried.items() if e is None]
    if not works:
        raise backend_error(tried)
    return works[0]


def open_renderer(model: mujoco.MjModel, width: int = SIZE, height: int = SIZE
                  ) -> mujoco.Renderer:
    """A ``mujoco.Renderer``; on a GL failure, GLBackendError after probing the backends."""
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as e:  # noqa: BLE001 (the GL stack raises anything)
        here = current_backend()
        tried = {here: probe_backend(here)}
        if tried[here] is None:  # the backend works: not a GL problem
            raise
        tried[here] = f"{type(e).__name__}: {e}"
        tried.update({n: probe_backend(n) for n in BACKENDS if n != here})
        raise backend_error(tried) from e


def forward_fill(x: np.ndarray, first: float = 0.0) -> np.ndarray:
    """NaN replaced by the last finite value along axis 0 (``first`` before any)."""
    ok = np.isfinite(x)
    idx = np.maximum.accumulate(np.where(ok, np.arange(len(x)).reshape(-1, *[1] * (x.ndim - 1)),
                                         0), axis=0)
    return np.where(np.take_along_axis(ok, idx, 0), np.take_along_axis(x, idx, 0), first)


def poses(xy: np.ndarray, fps: float) -> np.ndarray:
    """(T, N, 3) x, y, yaw with the yaw from the path (held while an agent stands still)."""
    heading = Trajectory(xy, fps).heading
    return np.concatenate([xy, forward_fill(heading)[..., None]], axis=-1)


@dataclass(frozen=True)
class Clip:
    """Per frame: fish (T, M, 3) and lure (T, 3) x, y, yaw (NaN: not shown)."""

    fish: np.ndarray
    lure: np.ndarray | None
    fps: float
    arena: Arena
    name: str = "clip"
    params: PhysicsParams = field(default_factory=PhysicsParams)
    carrier: np.ndarray | None = None  # (T, 3); default under the lure (hidden anyway)

    @property
    def n_frames(self) -> int:
        return self.fish.shape[0]

    def agents_xyz(self) -> tuple[np.ndarray, np.ndarray]:
        """World positions (T, N, 2) of fish then lure, and each one's height (N,)."""
        xy, z = [self.fish[..., :2]], [FISH_HEIGHT] * self.fish.shape[1]
        if self.lure is not None:
            xy.append(self.lure[:, None, :2])
            z.append(self.params.lure_height)
        return np.concatenate(xy, axis=1), np.array(z)


def clip_from_trajectory(traj: Trajectory, params: PhysicsParams | None = None) -> Clip:
    """Fish agents as fish, the first robot (if any) as the lure; the others as fish."""
    traj.require_identities("rendering")
    robots = traj.robot_indices[:1]
    fish = [i for i in range(traj.n_agents) if i not in robots]
    p = poses(traj.positions, traj.fps)
    return Clip(p[:, fish], p[:, robots[0]] if robots else None, traj.fps, traj.arena,
                traj.name, params or PhysicsParams())


def controller_clip(controller, trial: Trajectory, focal: int = 0, n_frames: int | None = None,
                    simulation=None) -> Clip:
    """Re-simulate a ``Controller`` replacing fish ``focal`` of ``trial`` (kinematic unless
    a ``simulation`` is given; with ReactiveFish the model fish's own paths). The lure's
    yaw is the physical one in physics, else from its path."""
    from .sim import KinematicSimulation, make_scenario
    sc = make_scenario(trial, focal, n_frames)
    if controller.spec.n_inputs != sc.n_inputs:
        raise ValueError(f"the controller expects {controller.spec.n_inputs} inputs; "
                         f"{trial.name} gives {sc.n_inputs}")
    sim = simulation or KinematicSimulation(controller.limits)
    args = (controller.spec, controller.genome[None], sc, controller.normalisation)
    if hasattr(sim, "rollout_group"):  # reactive model fish
        xy, fish_xy = (a[0] for a in sim.rollout_group(*args))
        fish = poses(fish_xy, trial.fps)
    else:
        xy = sim.rollout(*args)[0]
        fh = np.arctan2(sc.others_heading[..., 1], sc.others_heading[..., 0])
        fish = np.concatenate([sc.others_xy, forward_fill(fh)[..., None]], axis=-1)
    if sim.name == "physics":
        lure = np.column_stack([xy, sim.last["heading"][0]])
    else:
        lure = poses(xy[:, None], trial.fps)[:, 0]
    params = getattr(sim, "params", None) or getattr(getattr(sim, "backend", None), "params",
                                                      None)
    params = params if isinstance(params, PhysicsParams) else PhysicsParams()
    return Clip(fish, lure, trial.fps, trial.arena, f"{trial.name}-robot", params)


class OverheadRenderer:
    """Poses a clip's scene and renders it from the overhead camera (context manager)."""

    def __init__(self, clip: Clip, width: int = SIZE, height: int = SIZE):
        self.model = compile_model(clip.arena, clip.fish.shape[1], clip.params)
        self.data = mujoco.MjData(self.model)
        phys = LurePhysics(self.model)
        self.renderer = open_renderer(self.model, width, height)
        self.option = mujoco.MjvOption()
        self.option.geomgroup[2] = self.option.geomgroup[3] = 0
        for flag in ("SHADOW", "REFLECTION", "SKYBOX", "HAZE"):
            self.renderer.scene.flags[getattr(mujoco.mjtRndFlag, f"mjRND_{flag}")] = 0
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self.camera.fixedcamid = self.model.camera("overhead").id
        mujoco.mj_forward(self.model, self.data)  # cameras and lights, once
        n = clip.n_frames
        lure = clip.lure if clip.lure is not None else np.full((n, 3), np.nan)
        lure = np.where(np.isfinite(lure[:, :2]).all(axis=1, keepdims=True),
                        np.nan_to_num(lure), [*PARKED, 0.0])
        carrier = lure if clip.carrier is None else clip.carrier
        self.qpos = np.tile(self.data.qpos, (n, 1))
        q = phys.qpos
        self.qpos[:, [q["lure_x"], q["lure_y"], q["lure_yaw"]]] = lure
        self.qpos[:, [q["carrier_x"], q["carrier_y"], q["carrier_yaw"]]] = carrier
        m = clip.fish.shape[1]
        pos, quat = fish_mocap(clip.fish[..., :2].reshape(-1, 2), clip.fish[..., 2].ravel())
        self.mocap_pos, self.mocap_quat = pos.reshape(n, m, 3), quat.reshape(n, m, 4)

    def render(self, t: int, out: np.ndarray) -> np.ndarray:
        """Frame ``t`` as RGB into ``out`` (H, W, 3) uint8."""
        out[:] = self.render_raw(t, out)[::-1].copy()
        return out

    def render_raw(self, t: int, out: np.ndarray) -> np.ndarray:
        """Frame ``t`` as OpenGL reads it (RGB, bottom row first) into ``out``."""
        d = self.data
        d.qpos[:] = self.qpos[t]
        d.mocap_pos[:] = self.mocap_pos[t]
        d.mocap_quat[:] = self.mocap_quat[t]
        mujoco.mj_kinematics(self.model, d)
        r = self.renderer
        r.update_scene(d, self.camera, self.option)
        context, gl = getattr(r, "_mjr_context", None), getattr(r, "_gl_context", None)
        if context is None or gl is None:  # another mujoco version: the public path
            out[:] = r.render(out=out)[::-1].copy()
        else:  # skip render()'s flip and flag copies: the writer thread flips
            gl.make_current()
            mujoco.mjr_render(r._rect, r.scene, context)
            mujoco.mjr_readPixels(out, None, r._rect, context)
        return out

    def __enter__(self) -> OverheadRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.renderer.close()


def render_frames(clip: Clip, start: int = 0, stop: int | None = None) -> np.ndarray:
    """Frames ``start:stop`` of a clip as RGB (T, H, W, 3), without overlays."""
    frames = range(clip.n_frames)[start:stop]
    out = np.empty((len(frames), SIZE, SIZE, 3), np.uint8)
    with OverheadRenderer(clip) as r:
        for k, t in enumerate(frames):
            r.render(t, out[k])
    return out


class Overlay:
    """Trails (the last ``trails`` seconds as polylines) and a time stamp, drawn onto BGR
    frames through a white canvas and ``min``, so they never cover an agent."""

    def __init__(self, clip: Clip, trails: float = 0.0, stamp: bool = True):
        xy, z = clip.agents_xyz()
        uv = Camera(clip.params.tank_size).to_pixels(xy, z)
        # (N, T, 2) so that each agent's recent path is one contiguous slice; shift=4: 1/16 px
        self.px = np.ascontiguousarray(np.round(np.nan_to_num(uv) * 16).astype(np.int32)
                                       .transpose(1, 0, 2))
        self.ok = np.isfinite(uv).all(axis=-1).T
        self.colours = [FISH_TRAIL] * clip.fish.shape[1] + [LURE_TRAIL] * (clip.lure is not None)
        self.length, self.stamp, self.fps = int(round(trails * clip.fps)), stamp, clip.fps
        self.canvas = np.empty((SIZE, SIZE, 3), np.uint8)

    def __call__(self, bgr: np.ndarray, t: int) -> None:
        if not (self.length or self.stamp):
            return
        c = self.canvas
        c.fill(255)
        t0 = max(0, t - self.length)
        for k, colour in enumerate(self.colours if self.length else []):
            ok = self.ok[k, t0:t + 1]
            cuts = np.flatnonzero(np.diff(ok)) + 1
            segs = [r for r, o in zip(np.split(self.px[k, t0:t + 1], cuts), np.split(ok, cuts),
                                      strict=True) if o[0] and len(r) > 1]
            if segs:
                cv2.polylines(c, segs, False, colour, 1, cv2.LINE_AA, shift=4)
        if self.stamp:
            s = t / self.fps
            text = f"{int(s // 3600):02d}:{int(s // 60) % 60:02d}:{s % 60:05.2f}"
            x0, y0, _, y1 = STAMP_BOX  # the tracker leaves this box out
            cv2.putText(c, text, (x0 + 4, y1 - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.4, STAMP, 1,
                        cv2.LINE_AA)
        cv2.min(bgr, c, dst=bgr)


class Rendered(NamedTuple):
    path: Path
    frames: int
    seconds: float  # wall time of rendering + encoding
    fps: float  # frames / seconds


def _pipeline(renderer: OverheadRenderer, n: int, write: Callable[[np.ndarray, int], None],
              progress: bool, slots: int = 4) -> None:
    """Render frames 0..n-1 in this thread; convert and ``write`` them in a writer thread."""
    ring = np.empty((slots, SIZE, SIZE, 3), np.uint8)
    free: queue.Queue[int] = queue.Queue()
    ready: queue.Queue[tuple[int, int] | None] = queue.Queue()
    errors: list[BaseException] = []
    for i in range(slots):
        free.put(i)

    def writer() -> None:
        bgr, upright = np.empty((2, SIZE, SIZE, 3), np.uint8)
        while (item := ready.get()) is not None:
            t, i = item
            if not errors:
                try:
                    cv2.flip(ring[i], 0, dst=upright)
                    cv2.cvtColor(upright, cv2.COLOR_RGB2BGR, dst=bgr)
                    write(bgr, t)
                except BaseException as e:  # noqa: BLE001 (re-raised in the main thread)
                    errors.append(e)
            free.put(i)

    thread = threading.Thread(target=writer, name="lure-encoder", daemon=True)
    thread.start()
    try:
        for t in tqdm(range(n), desc="render", unit="frame", disable=not progress,
                      dynamic_ncols=True):
            if errors:
                break
            i = free.get()
            renderer.render_raw(t, ring[i])
            ready.put((t, i))
    finally:
        ready.put(None)
        thread.join()
    if errors:
        raise errors[0]


def render_video(clip: Clip, path: str | Path, trails: float = 0.0, stamp: bool = True,
                 progress: bool = True) -> Rendered:
    """Write the clip as a 500 x 500 mp4v video at the clip's frame rate, atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix or ".mp4",
                               dir=path.parent)
    os.close(fd)
    try:
        with OverheadRenderer(clip) as renderer:
            writer = cv2.VideoWriter(tmp, cv2.VideoWriter_fourcc(*"mp4v"), clip.fps,
                                     (SIZE, SIZE))
            if not writer.isOpened():
                raise RuntimeError(f"OpenCV cannot write mp4v video to {tmp}")
            overlay = Overlay(clip, trails, stamp)

            def write(bgr: np.ndarray, t: int) -> None:
                overlay(bgr, t)
                writer.write(bgr)
            t0 = time.perf_counter()
            try:
                _pipeline(renderer, clip.n_frames, write, progress)
            finally:
                writer.release()
            seconds = time.perf_counter() - t0
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return Rendered(path, clip.n_frames, seconds, clip.n_frames / seconds)


def render_benchmark(seconds: float = 20.0, trails: float = 2.0) -> float:
    """Frames per second of rendering + encoding the default data's trial 0 (5 fish, one
    shown as the lure) with trails and time stamp, at 500 x 500."""
    from .datasets import default
    trial = default()[0]
    n = int(round(seconds * trial.fps))
    clip = clip_from_trajectory(trial.frames(0, n).with_roles(("robot",) + ("fish",) * 4))
    with tempfile.TemporaryDirectory() as tmp:
        return render_video(clip, Path(tmp) / "bench.mp4", trails, progress=False).fps
