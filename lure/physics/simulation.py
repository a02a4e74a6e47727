"""The physics simulation: the same interface as the kinematic one, in MuJoCo.

For each camera frame the controllers of the whole population are evaluated batched
(numba kernels shared with the kinematic simulation) on what each robot perceives — its
lure's tracked pose and the replayed fish — giving target (v, w) for the lure; wheel
speeds follow from differential-drive kinematics, and one multi-threaded
``mujoco.rollout`` advances every individual ``substeps`` physics steps with the
replayed fish as mocap inputs. The robot's trajectory is the lure's physical position,
sampled at 15 FPS. Nothing calls back into Python within a frame.

The controller's own speed inputs are the lure's measured speeds over the last frame
(distance moved / dt and heading change / dt), exactly as the kinematic robot perceives
the distance it really moved; the next command adds the network's change to them.
"""

from __future__ import annotations

import math
import os

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from ..controllers import ControllerSpec
from ..limits import MotionLimits
from ..perception import Normalisation
from ..sim.base import Scenario
from ..sim.stepper import Stepper
from ..trajectory import wrap_angle
from .model import compile_model
from .params import PhysicsParams
from .physics import CONTROL_SPEC, FULL, LurePhysics
from .randomise import NOMINAL, Randomisation

WARNINGS = {  # MuJoCo warnings that make an evaluation invalid
    mujoco.mjtWarning.mjWARN_BADQACC: "instability (bad qacc)",
    mujoco.mjtWarning.mjWARN_BADQPOS: "instability (bad qpos)",
    mujoco.mjtWarning.mjWARN_BADQVEL: "instability (bad qvel)",
    mujoco.mjtWarning.mjWARN_CONTACTFULL: "contact buffer full",
    mujoco.mjtWarning.mjWARN_CNSTRFULL: "constraint buffer full",
}


class PhysicsError(RuntimeError):
    """A physics evaluation went wrong; names the individual(s) and the frame."""


class PhysicsSimulation:
    """MuJoCo simulation of the carrier robot, the magnet coupling and the lure."""

    name = "physics"

    def __init__(self, limits: MotionLimits | None = None, params: PhysicsParams | None = None,
                 randomisation: Randomisation | None = None, seed: int = 0,
                 threads: int | None = None):
        self.limits = limits or MotionLimits()
        self.params = params or PhysicsParams()
        self.randomisation = randomisation or NOMINAL
        self.seed = seed
        self.threads = threads or int(os.environ.get("LURE_PHYSICS_THREADS", os.cpu_count() or 1))
        self._pool: mj_rollout.Rollout | None = None
        self.last: dict[str, np.ndarray] = {}

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool = None

    def __del__(self) -> None:
        self.close()

    def _models(self, scenario: Scenario, p_count: int, first: int = 0
                ) -> tuple[list[mujoco.MjModel], np.ndarray]:
        """One model per individual (randomised draws) and each one's latency; the draw of
        individual ``first + i`` depends only on (seed, scenario, first + i)."""
        arena, n_fish = scenario.trial.arena, scenario.others_xy.shape[1]
        if self.randomisation == NOMINAL:
            return [compile_model(arena, n_fish, self.params)] * p_count, np.zeros(p_count, int)
        models, lat = [], []
        for i in range(p_count):
            rng = np.random.default_rng([self.seed, scenario.n_frames, scenario.focal,
                                         scenario.index or 0, first + i])
            params, latency = self.randomisation.draw(self.params, rng)
            models.append(compile_model(arena, n_fish, params))
            lat.append(latency)
        return models, np.array(lat)

    def stepper(self, spec: ControllerSpec, genomes: np.ndarray, scenario: Scenario,
                normalisation: Normalisation, first: int = 0) -> PhysicsStepper:
        """The population's robots in MuJoCo, one camera frame at a time."""
        return PhysicsStepper(self, spec, genomes, scenario, normalisation, first)

    def rollout(self, spec: ControllerSpec, genomes: np.ndarray, scenario: Scenario,
                normalisation: Normalisation, first: int = 0) -> np.ndarray:
        """Lure positions (P, T, 2) of each genome's robot among the replayed fish;
        genome i is individual ``first + i`` of the population (its random draws)."""
        st = self.stepper(spec, genomes, scenario, normalisation, first)
        p_count, n_frames = st.state.shape[0], scenario.n_frames
        paths = np.empty((p_count, n_frames, 2))
        heading = np.empty((p_count, n_frames))
        paths[:, 0], heading[:, 0] = st.xy, st.heading_unwrapped
        others = scenario.others_xy
        for t in range(n_frames - 1):
            oxy = np.broadcast_to(others[t], (p_count, *others.shape[1:]))
            ocs = np.broadcast_to(scenario.others_heading[t], oxy.shape)
            nxt = min(t + 1, n_frames - 1)
            st.step(oxy, ocs, others[nxt], scenario.others_heading[nxt])
            paths[:, t + 1], heading[:, t + 1] = st.xy, st.heading_unwrapped
        self.last = {"heading": heading, "latency": st.latency}
        return paths

    def wheel_speeds(self, command: np.ndarray) -> np.ndarray:
        """Differential drive: target (v, w) (..., 2) -> left, right wheel speeds (rad/s)."""
        half, radius = self.params.wheel_base / 2, self.params.wheel_radius
        v, w = command[..., 0], command[..., 1]
        return np.stack([v - w * half, v + w * half], axis=-1) / radius

    def _datas(self, model: mujoco.MjModel) -> list[mujoco.MjData]:
        if self._pool is None:
            self._pool = mj_rollout.Rollout(nthread=self.threads)
        return [mujoco.MjData(model) for _ in range(self.threads)]

    def _initial_state(self, models: list[mujoco.MjModel], pose: np.ndarray) -> np.ndarray:
        """Full-physics states with lure and carrier together, at rest, at ``pose``."""
        state = np.empty((len(models), mujoco.mj_stateSize(models[0], FULL)))
        done: dict[int, np.ndarray] = {}  # nominal physics: one model, placed once
        for i, m in enumerate(models):
            if id(m) not in done:
                d = mujoco.MjData(m)
                LurePhysics(m).place(d, np.asarray(pose[:2], float), float(pose[2]))
                done[id(m)] = np.empty(state.shape[1])
                mujoco.mj_getState(m, d, done[id(m)], FULL)
            state[i] = done[id(m)]
        return state

    def drive(self, scenario: Scenario, commands: np.ndarray, first: int = 0
              ) -> tuple[np.ndarray, np.ndarray]:
        """Open loop: commanded (v, w) per frame (P, T-1, 2) -> lure and carrier (x, y, yaw)
        per frame (P, T, 3) each, in one ``rollout`` call (the raw engine throughput)."""
        commands = np.asarray(commands, dtype=float)
        p_count, n = commands.shape[0], commands.shape[1]
        models, _ = self._models(scenario, p_count, first)
        phys = LurePhysics(models[0])
        datas = self._datas(models[0])
        state0 = self._initial_state(models, scenario.init[:3])
        sub = self.params.substeps
        control = np.empty((p_count, n * sub, phys.control_size))
        xy, cs = scenario.others_xy, scenario.others_heading
        for t in range(n):
            fish_t = min(t + 1, scenario.n_frames - 1)
            control[:, t * sub:(t + 1) * sub] = phys.control(
                self.wheel_speeds(commands[:, t]), xy[fish_t],
                np.arctan2(cs[fish_t, :, 1], cs[fish_t, :, 0]))[:, None, :]
        out = np.empty((p_count, n * sub, phys.state_size))
        self._pool.rollout(models, datas, state0, control, control_spec=CONTROL_SPEC,
                           skip_checks=True, nstep=n * sub, state=out)
        frames = np.concatenate([state0[:, None], out[:, sub - 1::sub]], axis=1)
        lure = phys.lure_pose(frames)
        carrier = np.concatenate([phys.carrier_xy(frames),
                                  frames[..., 1 + phys.qpos["carrier_yaw"]][..., None]], axis=-1)
        return lure, carrier

    def _check(self, datas: list[mujoco.MjData], state: np.ndarray, frame: int,
               phys: LurePhysics, substeps: int) -> None:
        """Fail loudly on NaN, a reset after instability, or a full buffer."""
        bad = np.flatnonzero(~np.isfinite(state).all(axis=1))
        expected = (frame + 1) * substeps * phys.model.opt.timestep
        reset = np.flatnonzero(np.abs(phys.time(state) - expected) > 1e-6)
        problems = [text for w, text in WARNINGS.items() for d in datas
                    if d.warning[w].number > 0]
        if bad.size or reset.size or problems:
            who = sorted(set(bad.tolist()) | set(reset.tolist()))
            raise PhysicsError(f"physics failed at frame {frame} (t = {expected:.3f} s): "
                               f"{', '.join(sorted(set(problems))) or 'non-finite state'}; "
                               f"individual(s) {who or 'unknown'}")


class PhysicsStepper(Stepper):
    """Robots in MuJoCo: ``state`` holds each lure's measured pose and speeds (x, y,
    heading, v, v_prev, w, w_prev); the controller perceives it with tracking noise."""

    def __init__(self, sim: PhysicsSimulation, spec: ControllerSpec, genomes: np.ndarray,
                 scenario: Scenario, normalisation: Normalisation, first: int = 0):
        super().__init__(spec, genomes, scenario, normalisation)
        p_count = self.state.shape[0]
        self.sim = sim
        self.models, self.latency = sim._models(scenario, p_count, first)
        self.phys = LurePhysics(self.models[0])
        self.substeps = sim.params.substeps
        if not math.isclose(self.substeps * self.models[0].opt.timestep, self.dt, rel_tol=1e-9):
            raise ValueError(f"{scenario.trial.name}: {scenario.trial.fps} FPS does not match "
                             f"the physics frame of {self.substeps} x "
                             f"{self.models[0].opt.timestep} s")
        self.datas = sim._datas(self.models[0])
        self.mj_state = sim._initial_state(self.models, scenario.init[:3])
        self.heading_unwrapped = self.phys.lure_pose(self.mj_state)[:, 2].copy()
        self.state[:, 3:] = 0.0  # the lure starts at rest
        # tracking noise: one generator per individual, so a result never depends on
        # which other individuals were evaluated in the same batch
        self.rngs = [np.random.default_rng([sim.seed, 1, scenario.n_frames, scenario.index or 0,
                                            first + i]) for i in range(p_count)]
        depth = int(self.latency.max()) + 1
        self.queue = np.zeros((depth, p_count, 2))  # commanded (v, w) of the last frames
        self.out = np.empty((p_count, self.substeps, self.phys.state_size))
        self.control = np.empty((p_count, self.substeps, self.phys.control_size))
        self.frame = 0

    def step(self, others_xy: np.ndarray, others_cs: np.ndarray,
             fish_xy: np.ndarray | None = None, fish_cs: np.ndarray | None = None) -> None:
        """One camera frame; ``fish_*`` (M, 2) pose the mocap fish (default: the first
        robot's view of the others)."""
        noise = self.sim.randomisation.tracking_noise
        perceived = self.state.copy()
        if noise > 0:
            m = others_xy.shape[1]
            draws = np.stack([g.normal(0, noise, (m + 1, 2)) for g in self.rngs])
            perceived[:, :2] += draws[:, 0]
            others_xy = others_xy + draws[:, 1:]
        y = self.outputs(perceived, others_xy, others_cs)
        self._fish = (others_xy[0] if fish_xy is None else fish_xy,
                      others_cs[0] if fish_cs is None else fish_cs)
        self.advance(y)

    def advance(self, outputs: np.ndarray) -> None:
        lim, st, p_count = self.sim.limits, self.state, self.state.shape[0]
        self.queue = np.roll(self.queue, 1, axis=0)
        self.queue[0, :, 0] = np.clip(st[:, 3] + lim.dv_max * outputs[:, 0], 0.0, lim.v_max)
        self.queue[0, :, 1] = np.clip(st[:, 5] + lim.dw_max * outputs[:, 1], -lim.w_max, lim.w_max)
        wheels = self.sim.wheel_speeds(self.queue[self.latency, np.arange(p_count)])
        fish_xy, fish_cs = self._fish
        self.control[:] = self.phys.control(wheels, fish_xy,
                                            np.arctan2(fish_cs[:, 1], fish_cs[:, 0]))[:, None]
        self.sim._pool.rollout(self.models, self.datas, self.mj_state, self.control,
                               control_spec=CONTROL_SPEC, skip_checks=True, nstep=self.substeps,
                               state=self.out)
        self.mj_state = self.out[:, -1]
        self.sim._check(self.datas, self.mj_state, self.frame, self.phys, self.substeps)
        self.frame += 1
        pose = self.phys.lure_pose(self.mj_state)
        moved = pose[:, :2] - st[:, :2]
        st[:, 4], st[:, 6] = st[:, 3], st[:, 5]
        st[:, 3] = np.hypot(moved[:, 0], moved[:, 1]) / self.dt
        st[:, 5] = wrap_angle(pose[:, 2] - self.heading_unwrapped) / self.dt
        st[:, 0:2], st[:, 2] = pose[:, :2], wrap_angle(pose[:, 2])
        self.heading_unwrapped = pose[:, 2].copy()
