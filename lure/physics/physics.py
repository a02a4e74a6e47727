"""Named accessors on the lure model, in the spirit of dm_control's ``Physics``.

``LurePhysics`` resolves every address once; its methods read or write an ``MjData``
(``lure_position(data)``) or a batch of full-physics state vectors as returned by
``mujoco.rollout`` (``lure_pose(states)``), so no other module does index arithmetic.
"""

from __future__ import annotations

import mujoco
import numpy as np

ROBOT = "robot/"
FULL = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
CONTROL_SPEC = (int(mujoco.mjtState.mjSTATE_CTRL) | int(mujoco.mjtState.mjSTATE_MOCAP_POS)
                | int(mujoco.mjtState.mjSTATE_MOCAP_QUAT))


class LurePhysics:
    """Addresses of the robot lure's joints, actuators and replayed fish in a model."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model

        def joint(name: str) -> tuple[int, int]:
            j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, ROBOT + name)
            if j < 0:
                raise KeyError(f"model has no joint {ROBOT + name}")
            return int(model.jnt_qposadr[j]), int(model.jnt_dofadr[j])

        def actuator(name: str) -> int:
            return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, ROBOT + name)

        names = ["lure_x", "lure_y", "lure_yaw", "carrier_x", "carrier_y", "carrier_z",
                 "carrier_yaw", "wheel_left", "wheel_right"]
        self.qpos = {n: joint(n)[0] for n in names}
        self.dof = {n: joint(n)[1] for n in names}
        self.wheels = np.array([actuator("wheel_left"), actuator("wheel_right")])
        self.fish_bodies = [b for b in range(model.nbody) if model.body_mocapid[b] >= 0]
        self.n_fish = len(self.fish_bodies)
        self.lure_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, ROBOT + "lure")
        # offsets inside a full-physics state vector: time | qpos | qvel | act | ...
        self.state_size = mujoco.mj_stateSize(model, FULL)
        self.control_size = mujoco.mj_stateSize(model, CONTROL_SPEC)
        self._sq = 1
        self._sv = 1 + model.nq

    # -- MjData ---------------------------------------------------------------
    def lure_position(self, data: mujoco.MjData) -> np.ndarray:
        return np.array([data.qpos[self.qpos["lure_x"]], data.qpos[self.qpos["lure_y"]]])

    def lure_heading(self, data: mujoco.MjData) -> float:
        return float(data.qpos[self.qpos["lure_yaw"]])

    def carrier_pose(self, data: mujoco.MjData) -> np.ndarray:
        """x, y, yaw of the carrier robot."""
        q = self.qpos
        return np.array([data.qpos[q["carrier_x"]], data.qpos[q["carrier_y"]],
                         data.qpos[q["carrier_yaw"]]])

    def wheel_speeds(self, data: mujoco.MjData) -> np.ndarray:
        """Angular velocities (rad/s) of the left and right wheels."""
        return np.array([data.qvel[self.dof["wheel_left"]], data.qvel[self.dof["wheel_right"]]])

    def coupling_offset(self, data: mujoco.MjData) -> float:
        """Horizontal distance between the lure and the carrier's magnet (m)."""
        return float(np.hypot(*(self.lure_position(data) - self.carrier_pose(data)[:2])))

    def place(self, data: mujoco.MjData, xy: np.ndarray, heading: float) -> None:
        """Put lure and carrier at rest at ``xy`` facing ``heading``."""
        mujoco.mj_resetData(self.model, data)
        q = self.qpos
        data.qpos[[q["lure_x"], q["lure_y"], q["lure_yaw"]]] = [xy[0], xy[1], heading]
        data.qpos[[q["carrier_x"], q["carrier_y"], q["carrier_yaw"]]] = [xy[0], xy[1], heading]
        mujoco.mj_forward(self.model, data)

    def set_fish(self, data: mujoco.MjData, xy: np.ndarray, heading: np.ndarray) -> None:
        """Pose the replayed fish (unknown ones are parked out of sight)."""
        data.mocap_pos[:], data.mocap_quat[:] = fish_mocap(xy, heading)

    # -- batches of rollout states ----------------------------------------------
    def lure_pose(self, states: np.ndarray) -> np.ndarray:
        """(..., 3): lure x, y, yaw from full-physics state vectors (..., state_size)."""
        q = self.qpos
        return states[..., [self._sq + q["lure_x"], self._sq + q["lure_y"],
                            self._sq + q["lure_yaw"]]]

    def carrier_xy(self, states: np.ndarray) -> np.ndarray:
        q = self.qpos
        return states[..., [self._sq + q["carrier_x"], self._sq + q["carrier_y"]]]

    def time(self, states: np.ndarray) -> np.ndarray:
        return states[..., 0]

    def control(self, wheel_speeds: np.ndarray, fish_xy: np.ndarray, fish_heading: np.ndarray
                ) -> np.ndarray:
        """Control vectors (P, control_size): wheel targets (P, 2) and fish mocap poses."""
        p = wheel_speeds.shape[0]
        out = np.zeros((p, self.control_size))
        out[:, self.wheels] = wheel_speeds
        nu = self.model.nu
        pos, quat = fish_mocap(fish_xy, fish_heading)
        out[:, nu:nu + 3 * self.n_fish] = pos.ravel()
        out[:, nu + 3 * self.n_fish:] = quat.ravel()
        return out


def fish_mocap(xy: np.ndarray, heading: np.ndarray, z: float = 0.02
               ) -> tuple[np.ndarray, np.ndarray]:
    """Mocap positions (M, 3) and quaternions (M, 4) of fish at ``xy`` facing ``heading``.

    A fish whose position is unknown is parked below the table, out of the camera's view;
    an unknown heading shows the fish facing +x.
    """
    xy = np.asarray(xy, dtype=float)
    known = np.isfinite(xy).all(axis=1)
    h = np.where(np.isfinite(heading), heading, 0.0)
    pos = np.column_stack([np.where(known, xy[:, 0], 0.5), np.where(known, xy[:, 1], 0.5),
                           np.where(known, z, -1.0)])
    quat = np.column_stack([np.cos(h / 2), np.zeros_like(h), np.zeros_like(h), np.sin(h / 2)])
    return pos, quat
