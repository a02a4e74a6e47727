"""lure: evolve neural controllers for a robotic zebrafish lure."""

import os

# headless by default: MuJoCo binds its GL backend when first imported, so choose before
os.environ.setdefault("MUJOCO_GL", "egl")

# ruff: noqa: E402

from .arena import RingArena, SquareArena, fit_arena, fit_ring, fit_square
from .errors import DataError
from .trajectory import FISH, ROBOT, Trajectory

__all__ = ["FISH", "ROBOT", "DataError", "RingArena", "SquareArena", "Trajectory",
           "fit_arena", "fit_ring", "fit_square"]
__version__ = "0.1.0"
